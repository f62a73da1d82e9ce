//! ROS 2 names and logs as rcl does them (issue 11, item 3), tested as a ROS 2 user would:
//! a session in namespace `/lab` with the default log filter (no `RUST_LOG`). A relative remap
//! moves a topic within the namespace, `--log-level` sets levels globally and per logger (on
//! the terminal and on `/rosout`), `/rosout` names the logger `lab.maze_world`, an undeclared
//! `-p` is ignored with one warning, and a clean run prints no ERROR line. The observer is the
//! pip Cyclone DDS peer. Inside the loopback namespace only.

mod common;

use common::dds::{assert_isolated, finish, peer, root, Killer};

use std::process::{Child, Command, Stdio};
use std::time::Duration;

const TRIALS: usize = 3;

fn node(bin: &str, domain: u16, params: &[&str], ros: &[&str]) -> Child {
    assert_isolated();
    Command::new(bin)
        .env("ROS_DOMAIN_ID", domain.to_string())
        .env_remove("RUST_LOG")
        .args(["--ros-args", "--params-file"])
        .arg(root().join("config/sim2_leader_red.yaml"))
        .args(["-r", "__ns:=/lab", "-p", "runs:=1", "-p", &format!("trials:={TRIALS}"), "-p", "observers:=1"])
        .args(params.iter().flat_map(|p| ["-p", p]))
        .args(ros)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("node starts")
}

/// What a node printed on stderr, after it ended well.
fn stderr_of(child: &mut Child) -> String {
    use std::io::Read as _;
    let status = common::dds::wait_for(child, Duration::from_secs(60));
    let mut log = String::new();
    if let Some(mut e) = child.stderr.take() {
        let _ = e.read_to_string(&mut log);
    }
    assert!(status.success(), "a node exited with {status}:\n{log}");
    log
}

#[test]
fn a_namespaced_session_remaps_logs_and_names_as_rcl_does() {
    assert_isolated();
    let domain = 152;
    let mut all = Killer(vec![peer(
        domain,
        &["observe", "--trials", &TRIALS.to_string(), "--ns", "/lab", "--rename", "agents/white/pose=white_hand"],
    )]);
    let remap = ["-r", "agents/white/pose:=white_hand"];
    all.0.push(node(env!("CARGO_BIN_EXE_agent_node"), domain, &["seat:=white"], &["--log-level", "warn"]));
    all.0.push(node(env!("CARGO_BIN_EXE_agent_node"), domain, &["seat:=grey", "not_a_parameter:=3"], &[]));
    all.0.push(node(
        env!("CARGO_BIN_EXE_world_node"),
        domain,
        &["seat:=white"],
        &[remap[0], remap[1], "--log-level", "lab.maze_world:=debug"],
    ));
    let observed = finish(&mut all.0[0], Duration::from_secs(90));
    let logs: Vec<String> = all.0.iter_mut().skip(1).map(stderr_of).collect();
    let (white, grey, world) = (&logs[0], &logs[1], &logs[2]);
    let v: serde_json::Value = serde_json::from_str(observed.trim()).expect("observer JSON");
    // The relative remap moved the world's white pose to /lab/white_hand, and nothing was lost.
    let steps = v["counts"]["world/state"].as_u64().unwrap();
    assert!(steps >= TRIALS as u64, "{v}");
    assert_eq!(v["counts"]["agents/white/pose"], steps, "{v}");
    assert_eq!(v["counts"]["world/outcome"], TRIALS as u64, "{v}");
    // No ERROR line in a clean run, with the default filter.
    for (name, log) in [("white", white), ("grey", grey), ("world", world)] {
        assert!(!log.contains(" ERROR "), "{name} logged an error:\n{log}");
    }
    // --log-level warn: no INFO record of ours on the white agent's terminal or /rosout.
    assert!(!white.contains("INFO  interactive_inference"), "{white}");
    // --log-level lab.maze_world:=debug: the world's debug records show.
    assert!(world.contains("DEBUG interactive_inference"), "{world}");
    assert!(grey.contains("INFO  interactive_inference"), "the default level is info: {grey}");
    // An undeclared -p is ignored with one warning naming it.
    assert_eq!(grey.lines().filter(|l| l.contains("not_a_parameter")).count(), 1, "{grey}");
    assert!(grey.contains("WARN") && grey.contains("-p not_a_parameter:=3"), "{grey}");
    let rosout = v["rosout"].as_array().unwrap();
    assert!(
        rosout.iter().any(|r| r["name"] == "lab.maze_world" && r["msg"].as_str().unwrap().contains("step_round_trip")),
        "the world's logger on /rosout: {rosout:?}"
    );
    assert!(
        !rosout.iter().any(|r| r["name"] == "lab.white_agent" && r["level"].as_u64().unwrap() < 30),
        "white's /rosout at warn: {rosout:?}"
    );
}
