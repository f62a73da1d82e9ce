//! Inputs a hostile or careless user gives the CLI (issue 9): each ends in a clear error (exit
//! status 2, never a panic's 101) within seconds, naming what is wrong; a closed pipe ends a
//! command quietly.

mod common;

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_interactive_inference"));
    c.env("RUST_LOG", "warn");
    c
}

fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ii-hostile-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs `cmd`, which must fail with exit status 2 within `limit`; returns its stderr.
fn refused(mut cmd: Command, limit: Duration) -> String {
    let start = Instant::now();
    let out = cmd.output().expect("runs");
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(start.elapsed() < limit, "took {:?}: {err}", start.elapsed());
    err
}

fn simulate(config: &Path, out: &Path, extra: &[&str]) -> Command {
    let mut c = bin();
    c.arg("simulate").arg("--config").arg(config).arg("--out").arg(out).args(extra);
    c
}

#[test]
fn configs_that_would_exhaust_memory_or_time_are_refused_quickly() {
    let dir = scratch("config");
    let out = dir.join("out");
    let e = refused(simulate(Path::new("/dev/zero"), &out, &[]), Duration::from_secs(5));
    assert!(e.contains("/dev/zero") && e.contains("longer than 1048576 bytes"), "{e}");
    let deep = dir.join("deep.yaml");
    let nested = format!("/**:\n  ros__parameters:\n    experiment: {}x{}\n", "[".repeat(250_000), "]".repeat(250_000));
    std::fs::write(&deep, nested).unwrap();
    let e = refused(simulate(&deep, &out, &[]), Duration::from_secs(5));
    assert!(e.contains("deep.yaml") && e.contains("nested deeper than 32 levels"), "{e}");
    let sim1 = common::config("sim1_leaderless.yaml");
    let e = refused(simulate(&sim1, &out, &["--threads", "100000000"]), Duration::from_secs(5));
    assert!(e.contains("--threads 100000000"), "{e}");
    let e = refused(simulate(&sim1, &out, &["--trials", "1000000000"]), Duration::from_secs(5));
    assert!(e.contains("command line `--trials 1000000000`") && e.contains("at most 100000"), "{e}");
    let e = refused(simulate(&sim1, &out, &["--runs", "100000", "--trials", "100", "--steps"]), Duration::from_secs(5));
    assert!(e.contains("10000000 trials with --steps") && e.contains("GB in memory"), "{e}");
    let open = dir.join("open.yaml");
    let rows = format!("[{}]", vec![format!("\"{}\"", ".".repeat(100)); 100].join(", "));
    let text =
        std::fs::read_to_string(&sim1).unwrap().replace(r#"[".....", ".#.#.", ".....", ".#.#.", "....."]"#, &rows);
    std::fs::write(&open, text).unwrap();
    let e = refused(simulate(&open, &out, &[]), Duration::from_secs(5));
    assert!(e.contains("maze.rows") && e.contains("at most 32 rows and columns"), "{e}");
}

/// A golden trace with one field changed by `edit`.
fn edited_trace(dir: &Path, name: &str, edit: impl Fn(&mut serde_json::Value)) -> PathBuf {
    let text = std::fs::read_to_string(common::fixture("trace_LF_RED_rep100.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    edit(&mut v);
    let path = dir.join(name);
    std::fs::write(&path, v.to_string()).unwrap();
    path
}

#[test]
fn malformed_traces_are_errors_naming_the_field_not_panics_or_hangs() {
    let dir = scratch("trace");
    let agent = |v: &mut serde_json::Value| v["trials"][0]["agents"][1].clone();
    type Edit = Box<dyn Fn(&mut serde_json::Value)>;
    let cases: Vec<(&str, Edit, &str)> = vec![
        (
            "iter.json",
            Box::new(|v| v["trials"][0]["agents"][0]["N_iter"] = 1_000_000_000.into()),
            "`N_iter` = 1000000000",
        ),
        (
            "lnc.json",
            Box::new(|v| v["trials"][0]["agents"][0]["lnC"].as_array_mut().unwrap().push(serde_json::json!([0.0]))),
            "`lnC` has 5 rows",
        ),
        (
            "d.json",
            Box::new(|v| {
                v["trials"][0]["agents"][1]["D"].as_array_mut().unwrap().pop();
            }),
            "agent 2: `D` has 2 rows",
        ),
        (
            "three.json",
            Box::new(move |v| {
                let a = agent(v);
                v["trials"][0]["agents"].as_array_mut().unwrap().push(a)
            }),
            "3 agents, expected 2",
        ),
        ("draw.json", Box::new(|v| v["trials"][0]["agents"][0]["steps"][0]["u"] = 99.into()), "u = 99"),
    ];
    for (name, edit, says) in cases {
        let path = edited_trace(&dir, name, edit);
        let mut c = bin();
        c.arg("replay-trace").arg(&path);
        let start = Instant::now();
        let out = c.output().unwrap();
        let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
        assert!(!text.contains("panicked") && matches!(out.status.code(), Some(1 | 2)), "{name}: {text}");
        assert!(text.contains(says), "{name}: {text}");
        assert!(start.elapsed() < Duration::from_secs(10), "{name} took {:?}", start.elapsed());
    }
}

/// Starts `cmd` with stdout piped, reads one line, closes the pipe: the command must end
/// without a panic.
fn first_line_then_close(mut cmd: Command) {
    let mut child = cmd.stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap()).read_line(&mut line).unwrap();
    assert!(!line.is_empty());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success() && !err.contains("panicked"), "{:?}: {err}", out.status);
}

#[test]
fn a_closed_pipe_ends_a_command_quietly() {
    let dir = scratch("pipe");
    let run = dir.join("run");
    assert!(simulate(&common::config("sim1_leaderless.yaml"), &run, &["--runs", "3", "--trials", "200"])
        .status()
        .unwrap()
        .success());
    let mut c = bin();
    c.arg("summarize").arg(&run);
    first_line_then_close(c);
    let mut c = bin();
    c.args(["policy-values", "--sweep", "--config"]).arg(common::config("sim2_leader_red.yaml"));
    first_line_then_close(c);
    let mut c = bin();
    c.arg("replay-trace").arg(common::fixture("trace_FF_rep100.json"));
    first_line_then_close(c);
}
