//! Stop and resume (issue 9, decision 0017): a node stopped with SIGSTOP (Ctrl-Z, a debugger, a
//! suspend) and resumed with SIGCONT goes on as if nothing happened when the pause is shorter
//! than the step timeout, and so does a world stopped for longer; a longer pause of an agent
//! turns the trials in between into failures that name it, and the agent plays on afterwards.
//! Loopback-only namespace, one domain each.

mod common;

use common::dds::{assert_isolated, node, offline_trials, root, wait_for, Killer};
use std::process::{Child, Command};
use std::time::Duration;

const LOG: &str = "info,rustdds=error,ros2_client=off";

fn signal(child: &Child, sig: &str) {
    assert!(Command::new("kill").args([sig, &child.id().to_string()]).status().unwrap().success());
}

/// World and both agents (1 run × `trials`), the world paced; `pause` stops process `which`
/// (0 white, 1 grey, 2 world) for `stopped` once the session is under way. Returns the
/// world's outcomes.csv and trials.csv.
fn session(domain: u16, trials: u32, which: usize, stopped: Duration, step_timeout: &str) -> (String, String) {
    assert_isolated();
    let out = std::env::temp_dir().join(format!("ii-stop-{domain}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let cfg = root().join("config/sim2_leader_red.yaml");
    let base = [format!("runs:={}", 1), format!("trials:={trials}")];
    let with = |extra: &[String]| base.iter().cloned().chain(extra.iter().cloned()).collect::<Vec<_>>();
    let world =
        with(&["step_period:=0.03".into(), format!("step_timeout:={step_timeout}"), format!("out:={}", out.display())]);
    let mut nodes = Killer(vec![
        node(env!("CARGO_BIN_EXE_agent_node"), domain, &cfg, &with(&["seat:=white".into()]), LOG, false),
        node(env!("CARGO_BIN_EXE_agent_node"), domain, &cfg, &with(&["seat:=grey".into()]), LOG, false),
        node(env!("CARGO_BIN_EXE_world_node"), domain, &cfg, &world, LOG, false),
    ]);
    std::thread::sleep(Duration::from_millis(2500));
    signal(&nodes.0[which], "-STOP");
    std::thread::sleep(stopped);
    signal(&nodes.0[which], "-CONT");
    for (i, n) in nodes.0.iter_mut().enumerate() {
        let status = wait_for(n, Duration::from_secs(90));
        assert!(status.success(), "process {i} after the pause: {status}");
    }
    let read = |f: &str| std::fs::read_to_string(out.join(f)).unwrap();
    (read("outcomes.csv"), read("trials.csv"))
}

#[test]
fn a_short_pause_of_any_node_changes_nothing() {
    let cfg = root().join("config/sim2_leader_red.yaml");
    let offline =
        offline_trials(&cfg, "1", "20", &std::env::temp_dir().join(format!("ii-stop-off-{}", std::process::id())));
    // A world stopped longer than its own step timeout finds the actions waiting when it resumes:
    // nobody is blamed for its pause.
    for (which, domain, stopped, timeout) in [(1, 111, 800, "3.0"), (2, 112, 800, "3.0"), (2, 114, 3000, "1.0")] {
        let (outcomes, trials) = session(domain, 20, which, Duration::from_millis(stopped), timeout);
        assert!(!outcomes.contains("timeout"), "process {which}:\n{outcomes}");
        assert_eq!(trials, offline, "a pause of process {which} changed the trials");
    }
}

#[test]
fn a_long_pause_of_an_agent_fails_the_trials_in_between_and_the_agent_plays_on() {
    // Stopped for 4 s with a 1 s step timeout: the world records the trials it could not play
    // as failures naming grey, and grey, resumed, plays the rest (the watchdog, counting its own
    // ticks, does not take the pause for a dead participant).
    let (outcomes, _) = session(113, 30, 1, Duration::from_secs(4), "1.0");
    let rows: Vec<Vec<&str>> = outcomes.lines().skip(1).map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 30, "{outcomes}");
    let failed: Vec<usize> = rows.iter().enumerate().filter(|(_, r)| r[4] == "timeout: grey").map(|(i, _)| i).collect();
    assert!(!failed.is_empty(), "the pause was meant to outlast the step timeout:\n{outcomes}");
    assert!(rows.iter().all(|r| r[4].is_empty() || r[4] == "timeout: grey"), "only grey is blamed:\n{outcomes}");
    let last = *failed.last().unwrap();
    assert!(rows[last + 1..].iter().filter(|r| r[4].is_empty()).count() >= 2, "grey played on:\n{outcomes}");
}
