//! The research CLI end to end: byte-identical outputs whatever the thread count, summaries,
//! replay exit codes, policy tables, figures, and clear errors on bad input.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_interactive_inference"));
    c.env("RUST_LOG", "warn");
    c
}

fn ok(out: Output) -> String {
    assert!(
        out.status.success(),
        "exit {:?}\nstdout:\n{}\nstderr:\n{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ii-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn simulate(config: &str, out: &Path, extra: &[&str]) -> String {
    let cfg = common::config(config);
    let mut c = bin();
    c.args(["simulate", "--config"]).arg(&cfg).arg("--out").arg(out).args(extra);
    ok(c.output().unwrap())
}

#[test]
fn simulate_is_byte_identical_whatever_the_thread_count() {
    let (a, b) = (tmp("t1"), tmp("t2"));
    simulate(
        "sim2_leader_red.yaml",
        &a,
        &["--runs", "7", "--trials", "4", "--seed", "42", "--steps", "--threads", "1"],
    );
    simulate(
        "sim2_leader_red.yaml",
        &b,
        &["--runs", "7", "--trials", "4", "--seed", "42", "--steps", "--threads", "2"],
    );
    let sweep = std::fs::read_to_string(a.join("signalling_sweep.csv")).unwrap();
    assert_eq!(sweep.lines().count(), 1 + 14, "the leader's sweep over MODEL.md §13.2's grid");
    assert!(
        sweep.contains("-145.961") || sweep.lines().any(|l| l.starts_with("0.3,") && l.contains(",-145.96")),
        "{sweep}"
    );
    let figs = a.join("figures");
    ok(bin().arg("plot").arg(&a).arg("--out").arg(&figs).output().unwrap());
    assert!(std::fs::read_to_string(figs.join("signalling_sweep.svg")).unwrap().contains("<svg"));
    for f in ["trials.csv", "steps.jsonl", "first_step_values.csv", "signalling_sweep.csv"] {
        let (x, y) = (std::fs::read(a.join(f)).unwrap(), std::fs::read(b.join(f)).unwrap());
        assert!(!x.is_empty() && x == y, "{f} differs between 1 and 2 threads");
    }
    let csv = std::fs::read_to_string(a.join("trials.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 7 * 4);
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    for col in [
        "run",
        "trial",
        "outcome",
        "white_path",
        "grey_path",
        "white_class",
        "grey_class",
        "kl_step2",
        "white_b1",
        "white_entropy",
        "grey_b4",
        "grey_entropy",
    ] {
        assert!(header.contains(&col), "missing column {col}");
    }
    let first: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
    assert!(first[4].starts_with("19-") && first[5].starts_with("3-"), "paths start at the starts: {first:?}");
    let steps = std::fs::read_to_string(a.join("steps.jsonl")).unwrap();
    let line: serde_json::Value = serde_json::from_str(steps.lines().next().unwrap()).unwrap();
    assert_eq!(line["allowed"].as_array().unwrap().len(), 25);
    assert!((line["g"][20].as_f64().unwrap() + 146.732).abs() < 1e-3, "leader G21 at t=1");
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(a.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["seed"], 42);
    assert_eq!(manifest["runs"], 7);
    assert_eq!(manifest["config"]["experiment"], "sim2_leader_red");
    assert!(manifest["rng"].as_str().unwrap().contains("ChaCha20"));
    // A different seed gives different trials.
    let c = tmp("t3");
    simulate("sim2_leader_red.yaml", &c, &["--runs", "7", "--trials", "4", "--seed", "43"]);
    assert_ne!(std::fs::read(a.join("trials.csv")).unwrap(), std::fs::read(c.join("trials.csv")).unwrap());
}

#[test]
fn summarize_and_plot_a_batch() {
    let d = tmp("sp");
    simulate("sim1_leaderless.yaml", &d, &["--runs", "10", "--trials", "6"]);
    let table = ok(bin().arg("summarize").arg(&d).output().unwrap());
    assert!(table.contains("block means") && table.contains("colour switches"), "{table}");
    let summary = std::fs::read_to_string(d.join("summary.csv")).unwrap();
    assert_eq!(summary.lines().count(), 1 + 6);
    let figs = d.join("figures");
    let listed = ok(bin().arg("plot").arg(&d).arg("--out").arg(&figs).output().unwrap());
    for name in [
        "beliefs",
        "outcomes",
        "kl",
        "strategies",
        "success_histogram",
        "outcome_grid",
        "epistemic_vs_pragmatic",
        "policy_values",
    ] {
        let svg = std::fs::read_to_string(figs.join(format!("{name}.svg"))).unwrap();
        assert!(svg.contains("<svg") && svg.contains("<text"), "{name}.svg has no text");
        let png = std::fs::read(figs.join(format!("{name}.png"))).unwrap();
        assert_eq!(&png[1..4], b"PNG", "{name}.png");
        assert!(listed.contains(&format!("{name}.svg")));
    }
}

#[test]
fn replay_trace_passes_fixtures_and_fails_a_corrupted_one() {
    let out = ok(bin().arg("replay-trace").arg(common::fixture("trace_KL_rep100.json")).output().unwrap());
    assert!(out.contains("PASS") && out.contains("max_rel"), "{out}");
    let text = std::fs::read_to_string(common::fixture("trace_FF_rep100.json")).unwrap();
    let bad = text.replacen("\"W\":0.5", "\"W\":0.6", 1);
    assert!(bad != text, "the corruption must apply");
    let f = tmp("bad.json");
    std::fs::write(&f, bad).unwrap();
    let out = bin().arg("replay-trace").arg(&f).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stdout).contains("FAIL"));
}

#[test]
fn policy_values_prints_the_fig_s5_table_and_the_sweep() {
    let cfg = common::config("sim2_leader_red.yaml");
    let out = ok(bin().args(["policy-values", "--agent", "1", "--config"]).arg(&cfg).output().unwrap());
    assert!(out.contains("-146.732") && out.contains("0.840922") && out.contains("W = 0.421559"), "{out}");
    let out = ok(bin().args(["policy-values", "--agent", "1", "--sweep", "--config"]).arg(&cfg).output().unwrap());
    assert!(out.contains("-145.961") && out.contains("-145.556"), "{out}");
    let out = ok(bin()
        .args(["policy-values", "--agent", "2", "--belief", "0.7,0,0,0.3", "--config"])
        .arg(&cfg)
        .output()
        .unwrap());
    assert!(out.contains("goal blue"), "{out}");
}

#[test]
fn bad_input_gets_a_clear_error_and_no_panic() {
    let d = tmp("bad");
    std::fs::create_dir_all(&d).unwrap();
    let cfg = d.join("broken.yaml");
    std::fs::write(&cfg, "/**:\n  ros__parameters:\n    experiment: x\n    runs: -1\n").unwrap();
    let out = bin().args(["simulate", "--config"]).arg(&cfg).arg("--out").arg(d.join("o")).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("broken.yaml") && err.contains("runs"), "{err}");
    assert!(!err.contains("panicked"));
    let out = bin().arg("summarize").arg(d.join("nothing-here")).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let out = bin()
        .args(["policy-values", "--agent", "3", "--config"])
        .arg(common::config("sim1_leaderless.yaml"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    std::fs::write(d.join("trials.csv"), "run,trial\n1,x\n").unwrap();
    let out = bin().arg("summarize").arg(&d).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("missing column"));
}

#[test]
fn a_run_directory_is_never_silently_reused() {
    let dir = std::env::temp_dir().join(format!("ii-cli-reuse-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let run = |extra: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_interactive_inference"))
            .env("RUST_LOG", "warn")
            .args(["simulate", "--runs", "2", "--trials", "3", "--config"])
            .arg(common::config("sim1_leaderless.yaml"))
            .arg("--out")
            .arg(&dir)
            .args(extra)
            .output()
            .unwrap()
    };
    assert!(run(&["--steps", "--bag", dir.join("bag").to_str().unwrap()]).status.success());
    let before = std::fs::read_to_string(dir.join("trials.csv")).unwrap();
    // A second run into it is refused and changes nothing.
    let again = run(&["--seed", "5"]);
    assert_eq!(again.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&again.stderr).contains("not empty"), "{}", String::from_utf8_lossy(&again.stderr));
    assert_eq!(std::fs::read_to_string(dir.join("trials.csv")).unwrap(), before);
    // --force clears the earlier run first: no stale steps.jsonl or bag beside the new run.
    assert!(run(&["--seed", "5", "--force"]).status.success());
    assert!(!dir.join("steps.jsonl").exists() && !dir.join("bag").exists());
    assert_ne!(std::fs::read_to_string(dir.join("trials.csv")).unwrap(), before);
    // A file a run did not write is never deleted: --force refuses.
    std::fs::write(dir.join("notes.txt"), "mine").unwrap();
    let mine = run(&["--force"]);
    assert_eq!(mine.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&mine.stderr).contains("notes.txt"));
    assert_eq!(std::fs::read_to_string(dir.join("notes.txt")).unwrap(), "mine");
}
