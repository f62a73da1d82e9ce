//! Standard ROS teleop drives a person's seat (issue 10): a Cyclone DDS stand-in for
//! `teleop_twist_keyboard` (Twist on `cmd_vel`) and one for the `joy` node (Joy on `joy`) each
//! move a `participant_node` seat (`-p input:=teleop`) along the leader's path to red against a
//! follower `agent_node`. Inside the loopback-only namespace only.

mod common;

use common::dds::{assert_isolated, finish, node, peer, root, wait_for, Killer};
use std::process::{Command, Stdio};
use std::time::Duration;

const LOG: &str = "info,rustdds=off,ros2_client=off";

fn drive(domain: u16, via: &str) -> serde_json::Value {
    assert_isolated();
    let cfg = root().join("config/sim2_leader_red.yaml");
    let base = ["runs:=1", "trials:=2"].map(String::from);
    let with = |extra: &[&str]| base.iter().cloned().chain(extra.iter().map(|s| s.to_string())).collect::<Vec<_>>();
    let out = std::env::temp_dir().join(format!("ii-teleop-{via}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let person = Command::new(env!("CARGO_BIN_EXE_participant_node"))
        .env("ROS_DOMAIN_ID", domain.to_string())
        .env("RUST_LOG", LOG)
        .args(["--ros-args", "--params-file"])
        .arg(&cfg)
        .args(
            with(&["seat:=white", "input:=teleop", "http_port:=0"]).iter().flat_map(|p| ["-p".to_string(), p.clone()]),
        )
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    let mut nodes = Killer(vec![
        person,
        node(env!("CARGO_BIN_EXE_agent_node"), domain, &cfg, &with(&["seat:=grey", "partner:=external"]), LOG, false),
        node(
            env!("CARGO_BIN_EXE_world_node"),
            domain,
            &cfg,
            &with(&["observers:=1", &format!("out:={}", out.display())]),
            LOG,
            false,
        ),
        peer(domain, &["teleop", "--via", via, "--path", "UULLD", "--trials", "2", "--timeout", "60"]),
    ]);
    let said = finish(&mut nodes.0[3], Duration::from_secs(90));
    for n in nodes.0.iter_mut().take(3) {
        assert!(wait_for(n, Duration::from_secs(60)).success());
    }
    serde_json::from_str(said.trim()).expect("the peer's JSON")
}

#[test]
fn a_twist_publisher_and_a_joy_publisher_each_drive_a_seat_to_red() {
    for (domain, via) in [(145, "twist"), (146, "joy")] {
        let report = drive(domain, via);
        let outcomes = report["outcomes"].as_array().unwrap();
        assert_eq!(outcomes.len(), 2, "{via}: {report}");
        for o in outcomes {
            assert_eq!(o["outcome"], "red", "{via}: {report}");
            assert_eq!(o["final_cell"], 10, "{via}: the seat reached the red button: {report}");
        }
    }
}
