//! The recorder node over DDS: a recorded session's bag opens in both Python readers and
//! `analyze` of it equals the world's trials; a recorder killed mid-session leaves a bag that
//! every reader opens, with its metadata and every message up to its last checkpoint.
//! Isolated namespace only.

mod common;

use common::dds::{analyze_bag, assert_isolated, finish, node, read_bag, root, Killer};
use std::time::Duration;

const LOG: &str = "warn,rustdds=error,ros2_client=off";

fn session(domain: u16, tag: &str, trials: &str, world_extra: &[&str]) -> (Killer, std::path::PathBuf) {
    assert_isolated();
    let dir = std::env::temp_dir().join(format!("ii-rec-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let cfg = root().join("config/sim2_leader_red.yaml");
    let base = ["runs:=1".to_string(), format!("trials:={trials}")];
    let with = |extra: &[&str]| base.iter().cloned().chain(extra.iter().map(|s| s.to_string())).collect::<Vec<_>>();
    let mut world = with(&["observers:=1"]);
    world.extend(world_extra.iter().map(|s| s.to_string()));
    world.push(format!("out:={}", dir.join("world").display()));
    let nodes = Killer(vec![
        node(
            env!("CARGO_BIN_EXE_recorder_node"),
            domain,
            &cfg,
            &with(&[&format!("out:={}", dir.join("bag").display())]),
            LOG,
            false,
        ),
        node(env!("CARGO_BIN_EXE_agent_node"), domain, &cfg, &with(&["observers:=1", "seat:=white"]), LOG, false),
        node(env!("CARGO_BIN_EXE_agent_node"), domain, &cfg, &with(&["observers:=1", "seat:=grey"]), LOG, false),
        node(env!("CARGO_BIN_EXE_world_node"), domain, &cfg, &world, LOG, false),
    ]);
    (nodes, dir)
}

#[test]
fn a_recorded_session_opens_in_both_readers_and_analyze_equals_the_world() {
    let (mut nodes, dir) = session(95, "clean", "6", &[]);
    for n in &mut nodes.0 {
        finish(n, Duration::from_secs(90));
    }
    let bag = dir.join("bag");
    let v = read_bag(&bag);
    assert!(v["rosbags"].get("error").is_none(), "rosbags: {}", v["rosbags"]);
    assert_eq!(v["rosbags"], v["mcap"], "the readers disagree");
    assert_eq!(v["mcap"]["counts"], v["mcap_stream"]["counts"]);
    let world = std::fs::read_to_string(dir.join("world/trials.csv")).unwrap();
    let steps: u64 = world.lines().skip(1).map(|l| l.split(',').nth(3).unwrap().parse::<u64>().unwrap()).sum();
    let c = &v["rosbags"]["counts"];
    assert_eq!(c["/world/state"], steps);
    assert_eq!(c["/agents/action"], 2 * steps);
    assert_eq!(c["/agents/white/pose"], steps);
    assert_eq!(c["/world/outcome"], 6);
    // The latched topics too: the world's own parameters (its seed and config) and markers.
    assert_eq!((c["/world/parameters"].as_u64(), c["/maze/markers"].as_u64()), (Some(1), Some(1)));
    assert_eq!(v["rosbags"]["parameters"]["experiment"], "sim2_leader_red");
    assert_eq!(
        analyze_bag(&bag, &dir.join("analysis")),
        world,
        "analyze of the recorded bag differs from the world's trials"
    );
    // A fit of a live session reads what each seat lived: the distributed run equals the
    // offline one, so the recorded seat records equal the offline run's; `fit` runs on it.
    let recorded = interactive_inference::bag::read_messages(&bag).unwrap();
    let exp = recorded.experiment.unwrap();
    let session = interactive_inference::interface::boundary::Session::of(&exp);
    for seat in interactive_inference::maze::Seat::BOTH {
        let trials = interactive_inference::bag::seat_trials(&recorded.messages, seat, &session);
        let from_bag = interactive_inference::fit::SeatRecord::new(seat, trials);
        assert_eq!(from_bag.trials.len(), 6);
        assert_eq!(from_bag, interactive_inference::fit::simulated_record(&exp, 1, seat).unwrap(), "{seat}");
    }
    let fit = std::process::Command::new(env!("CARGO_BIN_EXE_interactive_inference"))
        .arg("fit")
        .arg(&bag)
        .args(["--seat", "grey", "--params", "none", "--particles", "8", "--islands", "2", "--out"])
        .arg(dir.join("fit"))
        .status()
        .unwrap();
    assert!(fit.success());
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("fit/fit.json")).unwrap()).unwrap();
    assert_eq!(v["n_moves"].as_u64(), Some(steps), "every step of grey is scored");
    assert!(
        v["log_likelihood"].as_f64().unwrap() > steps as f64 * 0.2f64.ln(),
        "the agent fits better than a uniform guess"
    );
}

#[test]
fn a_killed_recorder_leaves_a_bag_that_opens_in_both_readers_up_to_its_last_checkpoint() {
    let (mut nodes, dir) = session(96, "killed", "30", &["step_period:=0.02"]);
    std::thread::sleep(Duration::from_millis(3000));
    nodes.0[0].kill().expect("kill the recorder");
    let _ = nodes.0[0].wait();
    for n in nodes.0.iter_mut().skip(1) {
        finish(n, Duration::from_secs(90));
    }
    let bag = dir.join("bag");
    let meta: serde_yaml::Value =
        serde_yaml::from_str(&std::fs::read_to_string(bag.join("metadata.yaml")).unwrap()).unwrap();
    let checkpointed = meta["rosbag2_bagfile_information"]["message_count"].as_u64().unwrap();
    assert!(checkpointed > 0, "no checkpoint before the kill");
    let v = read_bag(&bag);
    // The file ends at its last checkpoint with a summary and footer: every reader opens it.
    for reader in ["rosbags", "mcap", "mcap_stream"] {
        assert!(v[reader].get("error").is_none(), "{reader}: {}", v[reader]);
        assert!(v[reader].get("truncated").is_none(), "{reader} found a partial record");
    }
    assert_eq!(v["rosbags"], v["mcap"], "the readers disagree");
    assert_eq!(v["mcap"], v["mcap_stream"], "the seeking and streaming readers disagree");
    let stream = &v["mcap"];
    let total: u64 = stream["counts"].as_object().unwrap().values().map(|n| n.as_u64().unwrap()).sum();
    // metadata.yaml is rewritten just after the MCAP at each checkpoint, so it may lag one.
    assert!(total >= checkpointed, "{total} messages readable, {checkpointed} checkpointed");
    let outcomes = stream["outcomes"].as_array().unwrap().len();
    assert!((1..30).contains(&outcomes), "the kill was meant to land mid-session: {outcomes} outcomes");
    // What was recorded is the world's run, trial for trial.
    let analyzed = analyze_bag(&bag, &dir.join("analysis"));
    let world = std::fs::read_to_string(dir.join("world/trials.csv")).unwrap();
    let rows: Vec<&str> = analyzed.lines().collect();
    assert!(rows.len() > 1);
    for (a, w) in rows.iter().zip(world.lines()) {
        assert_eq!(a, &w);
    }
}

#[test]
fn an_interrupted_recorder_finishes_its_bag_with_everything_it_received() {
    let (mut nodes, dir) = session(102, "interrupted", "30", &["step_period:=0.02"]);
    std::thread::sleep(Duration::from_millis(2500));
    let pid = nodes.0[0].id().to_string();
    assert!(std::process::Command::new("kill").args(["-INT", &pid]).status().unwrap().success());
    // Ctrl-C is a clean stop: exit 0, bag finished.
    finish(&mut nodes.0[0], Duration::from_secs(10));
    for n in nodes.0.iter_mut().skip(1) {
        finish(n, Duration::from_secs(90));
    }
    let bag = dir.join("bag");
    let v = read_bag(&bag);
    for reader in ["rosbags", "mcap", "mcap_stream"] {
        assert!(v[reader].get("error").is_none(), "{reader}: {}", v[reader]);
    }
    assert_eq!(v["rosbags"], v["mcap"]);
    let outcomes = v["mcap"]["outcomes"].as_array().unwrap().len();
    assert!((1..30).contains(&outcomes), "the signal was meant to land mid-session: {outcomes} outcomes");
    // The metadata was written after the last message: it counts every message in the file.
    let meta: serde_yaml::Value =
        serde_yaml::from_str(&std::fs::read_to_string(bag.join("metadata.yaml")).unwrap()).unwrap();
    let total: u64 = v["mcap"]["counts"].as_object().unwrap().values().map(|n| n.as_u64().unwrap()).sum();
    assert_eq!(meta["rosbag2_bagfile_information"]["message_count"].as_u64(), Some(total));
    let analyzed = analyze_bag(&bag, &dir.join("analysis"));
    let world = std::fs::read_to_string(dir.join("world/trials.csv")).unwrap();
    for (a, w) in analyzed.lines().zip(world.lines()) {
        assert_eq!(a, w);
    }
}
