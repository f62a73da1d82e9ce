//! Failure cases over DDS: a killed agent turns its trials into recorded failures and the run
//! goes on; when it comes back it is seated again; a late joiner still gets the latched layout.
//! Inside the loopback-only namespace only.

mod common;

use common::dds::{assert_isolated, python, root, wait_for as wait, Killer};
use std::process::{Child, Command, Stdio};
use std::time::Duration;

fn node(bin: &str, domain: u16, params: &[String]) -> Child {
    // Only the world's log is read (to know when it starts); nobody drains the others.
    let is_world = bin.ends_with("world_node");
    common::dds::node(
        bin,
        domain,
        &root().join("config/sim2_leader_red.yaml"),
        params,
        "info,rustdds=off,ros2_client=off",
        is_world,
    )
}

/// Blocks until the world has matched both agents and started playing (its log says so).
fn wait_until_started(world: &mut Child) {
    use std::io::{BufRead, BufReader};
    let stderr = world.stderr.take().expect("piped stderr");
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stderr).lines().map_while(Result::ok) {
            if line.contains("both agents matched") {
                let _ = tx.send(());
            }
        }
    });
    rx.recv_timeout(Duration::from_secs(60)).expect("the world did not start within 60 s");
}

/// A world and a white and a grey agent on `domain`, all with `runs:=1 trials:=N`, the agents
/// also with `agent`, the world also with `world`; returns once the world has started.
fn session(domain: u16, trials: u32, agent: &[&str], world: &[&str]) -> Killer {
    let with = |extra: &[&str]| {
        let base = ["runs:=1".to_string(), format!("trials:={trials}")];
        base.into_iter().chain(extra.iter().map(|s| s.to_string())).collect::<Vec<_>>()
    };
    let seat = |name: &str| with(&[agent, &[name]].concat());
    let mut nodes = Killer(vec![
        node(env!("CARGO_BIN_EXE_agent_node"), domain, &seat("seat:=white")),
        node(env!("CARGO_BIN_EXE_agent_node"), domain, &seat("seat:=grey")),
        node(env!("CARGO_BIN_EXE_world_node"), domain, &with(world)),
    ]);
    wait_until_started(&mut nodes.0[2]);
    nodes
}

#[test]
fn a_killed_agent_becomes_recorded_failures_and_is_seated_again_when_it_returns() {
    assert_isolated();
    let domain = 81;
    let out = std::env::temp_dir().join(format!("ii-fail-kill-{}", std::process::id()));
    let out_arg = format!("out:={}", out.display());
    let mut nodes = session(domain, 14, &[], &["step_period:=0.03", "step_timeout:=0.4", &out_arg]);
    std::thread::sleep(Duration::from_millis(800));
    nodes.0[1].kill().expect("kill grey");
    let _ = nodes.0[1].wait();
    std::thread::sleep(Duration::from_millis(1600));
    let grey = ["runs:=1", "trials:=14", "seat:=grey"].map(String::from);
    nodes.0.push(node(env!("CARGO_BIN_EXE_agent_node"), domain, &grey));
    let world = wait(&mut nodes.0[2], Duration::from_secs(90));
    assert!(world.success(), "the world must finish the run despite the crash: {world}");
    let csv = std::fs::read_to_string(out.join("outcomes.csv")).unwrap();
    assert_eq!(std::fs::read_to_string(out.join("trials.csv")).unwrap().lines().count(), 15);
    let rows: Vec<Vec<&str>> = csv.lines().skip(1).map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 14, "every trial is recorded:\n{csv}");
    let timed_out: Vec<usize> =
        rows.iter().enumerate().filter(|(_, r)| r[4] == "timeout: grey").map(|(i, _)| i + 1).collect();
    assert!(!timed_out.is_empty(), "the crash left no recorded failure:\n{csv}");
    assert!(rows.iter().filter(|r| r[4] == "timeout: grey").all(|r| r[2] == "fail"));
    let last_timeout = *timed_out.last().unwrap();
    let seated_again = rows.iter().skip(last_timeout).filter(|r| r[4].is_empty()).count();
    assert!(seated_again >= 2, "grey was not seated again after trial {last_timeout}:\n{csv}");
    assert!(rows[..timed_out[0] - 1].iter().all(|r| r[4].is_empty()), "failures before the crash:\n{csv}");
    let white = wait(&mut nodes.0[0], Duration::from_secs(30));
    assert!(white.success(), "the surviving agent must play on: {white}");
    // The timed-out trials carry no path class and no beliefs, and summaries leave them out.
    let trials = std::fs::read_to_string(out.join("trials.csv")).unwrap();
    let header: Vec<&str> = trials.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    for &t in &timed_out {
        let row: Vec<&str> = trials.lines().nth(t).unwrap().split(',').collect();
        for name in ["white_class", "grey_class", "white_b1", "grey_b4", "white_p_long", "kl_prior"] {
            assert_eq!(row[col(name)], "", "trial {t}: {name} of a timed-out trial");
        }
    }
    let s = Command::new(env!("CARGO_BIN_EXE_interactive_inference")).arg("summarize").arg(&out).output().unwrap();
    let said = String::from_utf8_lossy(&s.stdout);
    assert!(s.status.success(), "{}", String::from_utf8_lossy(&s.stderr));
    assert!(said.contains(&format!("{} trials failed for a reason", timed_out.len())), "{said}");
}

#[test]
fn a_late_joiner_gets_the_latched_layout_and_the_rest_of_the_run() {
    assert_isolated();
    let domain = 82;
    let python = python();
    let common = ["runs:=1".to_string(), "trials:=20".to_string()];
    let with = |extra: &[&str]| common.iter().cloned().chain(extra.iter().map(|s| s.to_string())).collect::<Vec<_>>();
    let mut nodes = Killer(vec![
        node(env!("CARGO_BIN_EXE_agent_node"), domain, &with(&["seat:=white"])),
        node(env!("CARGO_BIN_EXE_agent_node"), domain, &with(&["seat:=grey"])),
        node(env!("CARGO_BIN_EXE_world_node"), domain, &with(&["step_period:=0.02"])),
    ]);
    wait_until_started(&mut nodes.0[2]);
    std::thread::sleep(Duration::from_millis(800));
    let mut late = Command::new(&python)
        .env("PEER_DOMAIN", domain.to_string())
        .arg(root().join("tests/peers/cyclone_peer.py"))
        .args(["observe", "--trials", "3", "--timeout", "60"])
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let status = wait(&mut late, Duration::from_secs(90));
    assert!(status.success());
    let mut text = String::new();
    use std::io::Read;
    late.stdout.take().unwrap().read_to_string(&mut text).unwrap();
    let v: serde_json::Value = serde_json::from_str(text.trim()).expect("observer JSON");
    assert_eq!(v["counts"]["maze/layout"], 1, "the latched layout reaches a late joiner: {v}");
    assert_eq!(v["layout"]["experiment"], "sim2_leader_red");
    let first_trial = v["outcomes"][0]["trial"].as_u64().unwrap_or(0);
    assert!(first_trial > 1, "the observer was meant to join late: {v}");
    assert!(v["counts"]["world/state"].as_u64().unwrap_or(0) > 0);
    for n in &mut nodes.0 {
        assert!(wait(n, Duration::from_secs(60)).success());
    }
}

#[test]
fn an_interrupted_world_writes_the_trials_it_completed() {
    assert_isolated();
    let domain = 103;
    let out = std::env::temp_dir().join(format!("ii-int-world-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let out_arg = format!("out:={}", out.join("world").display());
    let mut nodes = session(domain, 30, &[], &["step_period:=0.02", &out_arg]);
    std::thread::sleep(Duration::from_millis(1500));
    let pid = nodes.0[2].id().to_string();
    assert!(Command::new("kill").args(["-INT", &pid]).status().unwrap().success());
    let status = wait(&mut nodes.0[2], Duration::from_secs(15));
    assert!(status.success(), "an interrupted world exits cleanly: {status}");
    let played = std::fs::read_to_string(out.join("world/trials.csv")).expect("trials.csv of the completed trials");
    let rows = played.lines().count() - 1;
    assert!((1..30).contains(&rows), "the signal was meant to land mid-session: {rows} trials");
    // The trials it kept are the run's trials, byte for byte.
    let offline =
        common::dds::offline_trials(&root().join("config/sim2_leader_red.yaml"), "1", "30", &out.join("offline"));
    let expected: Vec<&str> = offline.lines().take(rows + 1).collect();
    assert_eq!(played.lines().collect::<Vec<_>>(), expected);
}

#[test]
fn a_killed_world_leaves_every_completed_trial_and_the_agents_leave_when_it_is_gone() {
    assert_isolated();
    let domain = 106;
    let out = std::env::temp_dir().join(format!("ii-kill-world-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let out_arg = format!("out:={}", out.join("world").display());
    let mut nodes = session(domain, 30, &["world_timeout:=2"], &["step_period:=0.02", &out_arg]);
    std::thread::sleep(Duration::from_millis(1500));
    nodes.0[2].kill().expect("SIGKILL the world");
    let _ = nodes.0[2].wait();
    let played = std::fs::read_to_string(out.join("world/trials.csv")).expect("trials.csv is written as trials end");
    let outcomes = std::fs::read_to_string(out.join("world/outcomes.csv")).unwrap();
    let rows = played.lines().count() - 1;
    assert!((1..30).contains(&rows), "the kill was meant to land mid-session: {rows} trials");
    assert!(outcomes.lines().count() > rows, "every trial in trials.csv has its outcome: {outcomes}");
    let offline =
        common::dds::offline_trials(&root().join("config/sim2_leader_red.yaml"), "1", "30", &out.join("offline"));
    assert_eq!(played.lines().collect::<Vec<_>>(), offline.lines().take(rows + 1).collect::<Vec<_>>());
    // The agents notice the world is gone and leave with an error (world_timeout 2 s).
    for agent in nodes.0.iter_mut().take(2) {
        let status = wait(agent, Duration::from_secs(20));
        assert_eq!(status.code(), Some(2), "an agent must leave, with an error, once the world is gone");
    }
    // A directory that holds a run is refused before anything starts.
    let mut again = node(env!("CARGO_BIN_EXE_world_node"), domain, &["runs:=1".to_string(), out_arg]);
    assert_eq!(wait(&mut again, Duration::from_secs(10)).code(), Some(2));
    assert_eq!(std::fs::read_to_string(out.join("world/trials.csv")).unwrap(), played, "untouched");
}

#[test]
fn a_second_agent_for_a_held_seat_changes_nothing() {
    assert_isolated();
    let domain = 107;
    let out = std::env::temp_dir().join(format!("ii-dup-agent-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let out_arg = format!("out:={}", out.join("world").display());
    let mut nodes = session(domain, 16, &[], &["step_period:=0.03", "step_timeout:=5.0", &out_arg]);
    std::thread::sleep(Duration::from_millis(800));
    // A second white agent, on another seed, joins mid-session; while the first is paused its
    // answers come first, and the world refuses them: the seat is held.
    nodes.0.push(node(
        env!("CARGO_BIN_EXE_agent_node"),
        domain,
        &["runs:=1", "trials:=16", "seat:=white", "seed:=77"].map(String::from),
    ));
    std::thread::sleep(Duration::from_millis(1500));
    let pid = nodes.0[0].id().to_string();
    assert!(Command::new("kill").args(["-STOP", &pid]).status().unwrap().success());
    std::thread::sleep(Duration::from_millis(300));
    assert!(Command::new("kill").args(["-CONT", &pid]).status().unwrap().success());
    assert!(wait(&mut nodes.0[2], Duration::from_secs(90)).success());
    let timing = std::fs::read_to_string(out.join("world/timing.txt")).unwrap();
    let not_owner: u64 = timing.lines().find_map(|l| l.strip_prefix("rejected_not_owner ")?.parse().ok()).unwrap();
    assert!(not_owner > 0, "the second agent never came first: {timing}");
    // Its diagnostics on white's topic are refused too: only the seat's answerer is believed.
    let foreign: u64 = timing.lines().find_map(|l| l.strip_prefix("rejected_diagnostics ")?.parse().ok()).unwrap();
    assert!(foreign > 0, "the second agent's diagnostics were taken: {timing}");
    let offline =
        common::dds::offline_trials(&root().join("config/sim2_leader_red.yaml"), "1", "16", &out.join("offline"));
    assert_eq!(std::fs::read_to_string(out.join("world/trials.csv")).unwrap(), offline);
}
