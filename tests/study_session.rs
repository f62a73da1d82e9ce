//! A study session (issue 10): `interactive_inference study` runs two blocks (conditions in the
//! participant's Latin-square order) with a scripted participant in headless Chromium
//! (`tests/peers/study_browser.py`). The world node is killed during block 2; the session
//! stops with status 2, `--resume` replays what was recorded and goes on at the right trial,
//! and every trial and move is in the session's folder once. Inside the loopback namespace only.

mod common;

use common::dds::{assert_isolated, python, root, wait_for, Killer};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const TRIALS: usize = 3;
const THINK_MS: f64 = 120.0;
const STEP_TIMEOUT_S: f64 = 6.0;

fn study_file(dir: &Path, port: u16) -> PathBuf {
    let text = format!(
        "study: resume_test\nexperiment: {}\nperson: white\nseed: 99\npractice_trials: 1\n\
         trials_per_block: {TRIALS}\nstep_timeout: {STEP_TIMEOUT_S}\npause_between_trials: 0.3\nhttp_port: {port}\nlive_view_port: {}\n\
         conditions:\n\
         - {{name: person_leads_red, set: {{joint_goal: red, white.role: leader, grey.role: follower}}}}\n\
         - {{name: agent_leads_red, set: {{joint_goal: red, grey.role: leader, white.role: follower}}}}\n",
        root().join("config/sim2_leader_red.yaml").display(),
        port + 1
    );
    let path = dir.join("study.yaml");
    std::fs::write(&path, text).unwrap();
    path
}

fn study(domain: u16, file: &Path, out: &Path, resume: bool) -> std::process::Child {
    assert_isolated();
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_interactive_inference"));
    cmd.env("ROS_DOMAIN_ID", domain.to_string())
        .env("RUST_LOG", "info,rustdds=off,ros2_client=off")
        .args(["study", "--config"])
        .arg(file)
        .args(["--participant", "P2", "--out"])
        .arg(out)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    if resume {
        cmd.arg("--resume");
    }
    cmd.spawn().expect("study starts")
}

fn finished(child: std::process::Child, limit: Duration) -> Output {
    let start = Instant::now();
    let mut child = child;
    while child.try_wait().unwrap().is_none() {
        assert!(start.elapsed() < limit, "study did not end within {limit:?}");
        std::thread::sleep(Duration::from_millis(100));
    }
    child.wait_with_output().unwrap()
}

/// The pid of the running node `binary` whose command line mentions `path`.
fn node_pid(binary: &str, path: &Path) -> Option<i32> {
    let needle = path.to_str().unwrap();
    std::fs::read_dir("/proc").ok()?.flatten().find_map(|e| {
        let pid: i32 = e.file_name().to_str()?.parse().ok()?;
        let cmd = std::fs::read(e.path().join("cmdline")).ok()?;
        let cmd = String::from_utf8_lossy(&cmd).replace('\0', " ");
        (cmd.contains(binary) && cmd.contains(needle)).then_some(pid)
    })
}

fn rows(path: &Path) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.lines().skip(1).map(|l| l.split(',').map(String::from).collect()).collect()
}

#[test]
fn a_study_session_survives_a_killed_world_and_resumes_at_the_right_trial() {
    assert_isolated();
    let (domain, port) = (150, 18481);
    let dir = std::env::temp_dir().join(format!("ii-study-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let file = study_file(&dir, port);
    let out = dir.join("studies");
    let stop = dir.join("stop");
    let browser = Command::new(python())
        .current_dir(root().join("tests/peers"))
        .arg("study_browser.py")
        .arg(format!("http://127.0.0.1:{port}/"))
        .arg("--stop-file")
        .arg(&stop)
        .args(["--think", &THINK_MS.to_string(), "--timeout", "400"])
        .stdout(Stdio::piped())
        .spawn()
        .expect("the browser script starts");
    let mut browser = Killer(vec![browser]);
    // Participant 2 takes row 1 of the 2-condition square: agent_leads_red first.
    let session = out.join("P2");
    let block2 = session.join("blocks/02_person_leads_red");
    let first = study(domain, &file, &out, false);
    // Kill the world once block 2 has ended a trial.
    let start = Instant::now();
    while rows_or_empty(&block2.join("attempt_1/world/outcomes.csv")).is_empty() {
        assert!(start.elapsed() < Duration::from_secs(240), "block 2 ended no trial");
        std::thread::sleep(Duration::from_millis(50));
    }
    let world = node_pid("world_node", &block2.join("attempt_1")).expect("block 2's world is running");
    rustix::process::kill_process(rustix::process::Pid::from_raw(world).unwrap(), rustix::process::Signal::KILL)
        .unwrap();
    let stopped = finished(first, Duration::from_secs(60));
    let said = String::from_utf8_lossy(&stopped.stdout);
    assert_eq!(stopped.status.code(), Some(2), "{said}");
    assert!(said.contains("--resume"), "{said}");

    // Without --resume the participant's session is refused.
    let refused = finished(study(domain, &file, &out, false), Duration::from_secs(30));
    assert_eq!(refused.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&refused.stderr).contains("--resume"));

    let resumed = finished(study(domain, &file, &out, true), Duration::from_secs(240));
    assert!(resumed.status.success(), "{}", String::from_utf8_lossy(&resumed.stdout));
    std::fs::write(&stop, "").unwrap();
    assert!(wait_for(&mut browser.0[0], Duration::from_secs(30)).success());

    check_block2_resumed_at_the_right_trial(&block2);
    check_session_tables(&session);
    check_manifest_and_bag(&session, &block2);
}

fn rows_or_empty(path: &Path) -> Vec<Vec<String>> {
    if path.exists() {
        rows(path)
    } else {
        Vec::new()
    }
}

fn check_block2_resumed_at_the_right_trial(block2: &Path) {
    let before = rows(&block2.join("attempt_1/world/outcomes.csv"));
    let after = rows(&block2.join("attempt_2/world/outcomes.csv"));
    let prelude: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(block2.join("attempt_2/prelude.json")).unwrap()).unwrap();
    assert_eq!(prelude["trials"].as_array().unwrap().len(), before.len(), "the prelude holds every ended trial");
    let first_after: usize = after[0][1].parse().unwrap();
    assert_eq!(first_after, before.len() + 1, "resumed at the next trial: {before:?} then {after:?}");
    let trials: Vec<usize> = before.iter().chain(&after).map(|r| r[1].parse().unwrap()).collect();
    assert_eq!(trials, (1..=TRIALS).collect::<Vec<_>>(), "each trial of block 2 once");
}

fn check_session_tables(session: &Path) {
    let trials = rows(&session.join("trials.csv"));
    let keys: BTreeSet<(String, String)> = trials.iter().map(|r| (r[0].clone(), r[5].clone())).collect();
    assert_eq!((trials.len(), keys.len()), (2 * TRIALS, 2 * TRIALS), "every trial once: {trials:?}");
    assert!(trials.iter().all(|r| r[1] == if r[0] == "1" { "agent_leads_red" } else { "person_leads_red" }));
    assert!(trials.iter().all(|r| r[3] == "world" || r[3] == "bag"), "{trials:?}");
    let red = trials.iter().filter(|r| r[6] == "red").count();
    assert!(red >= 4, "the pair reached red in {red} of {} trials", trials.len());
    // One taken row per step the world executed, with a plausible reaction time.
    let responses = rows(&session.join("responses.csv"));
    for t in &trials {
        let (block, attempt, trial, steps) = (&t[0], &t[2], &t[5], t[7].parse::<usize>().unwrap());
        let moves: Vec<&Vec<String>> =
            responses.iter().filter(|r| (&r[0], &r[2], &r[5], r[3].as_str()) == (block, attempt, trial, "1")).collect();
        assert_eq!(moves.len(), steps, "block {block} trial {trial}: {moves:?}");
        for m in moves {
            let rt: f64 = m[14].parse().unwrap();
            let server_rt: f64 = m[15].parse().unwrap();
            assert!((THINK_MS - 20.0..STEP_TIMEOUT_S * 1e3).contains(&rt), "reaction time {rt} ms: {m:?}");
            assert!(server_rt >= rt - 50.0 && server_rt < STEP_TIMEOUT_S * 1e3, "server {server_rt} ms: {m:?}");
            assert!(m[13].parse::<u64>().unwrap() >= m[12].parse::<u64>().unwrap(), "key after shown: {m:?}");
        }
    }
}

fn check_manifest_and_bag(session: &Path, block2: &Path) {
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(session.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["complete"], true);
    assert_eq!(manifest["condition_order"], serde_json::json!(["agent_leads_red", "person_leads_red"]));
    assert_eq!(manifest["attempts"].as_array().unwrap().len(), 3);
    assert_eq!(manifest["blocks"][1]["seed"], 99 + 2000 + 2);
    // Each attempt's bag (the recorder's) holds the trials its world ended.
    let analyzed = common::dds::analyze_bag(&block2.join("attempt_2/bag"), &block2.join("analyzed"));
    let after = rows(&block2.join("attempt_2/world/outcomes.csv"));
    assert_eq!(analyzed.lines().count(), after.len() + 1, "{analyzed}");
    // The person's moves fit from both attempts' bags: every ended trial of the block counts,
    // the one the crash interrupted from the attempt that played it again.
    let before = rows(&block2.join("attempt_1/world/outcomes.csv"));
    let out = block2.join("fit");
    let fit = Command::new(env!("CARGO_BIN_EXE_interactive_inference"))
        .arg("fit")
        .arg(block2.join("attempt_1/bag"))
        .arg(block2.join("attempt_2/bag"))
        .args(["--seat", "white", "--params", "none", "--particles", "8", "--islands", "2", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(fit.status.success(), "{}", String::from_utf8_lossy(&fit.stderr));
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("fit.json")).unwrap()).unwrap();
    assert_eq!(v["n_trials"].as_u64(), Some((before.len() + after.len()) as u64), "{v}");
    assert_eq!(v["trials_left_out"], 0);
    assert!(v["n_moves"].as_u64().unwrap() > 0 && v["log_likelihood"].as_f64().unwrap().is_finite(), "{v}");
}
