//! The README's `launch_scripts/run_distributed.sh`, with `BAG=` set: the world, both agents
//! and a recorder as separate processes give the offline trials, and the bag analyzes to the
//! same; when the nodes fail, so does the script. Runs inside the loopback-only namespace (the
//! script's own `isolated` then nests).

mod common;

use common::dds::{analyze_bag, assert_isolated, offline_trials, root};
use std::process::Command;

#[test]
fn run_distributed_with_a_bag_gives_the_offline_trials_and_a_bag_that_analyzes_to_them() {
    assert_isolated();
    let out = std::env::temp_dir().join(format!("ii-script-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let cfg = root().join("config/sim2_leader_red.yaml");
    let run = Command::new(root().join("launch_scripts/run_distributed.sh"))
        .env("ROS_DOMAIN_ID", "104")
        .env("RUST_LOG", "warn,rustdds=error,ros2_client=off")
        .env("BAG", out.join("bag"))
        .arg(&cfg)
        .arg(out.join("dds"))
        // step_period is the world's parameter: the agents and the recorder leave it.
        .args(["-p", "runs:=1", "-p", "trials:=4", "-p", "step_period:=0.01"])
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let said = String::from_utf8_lossy(&run.stdout);
    assert!(said.contains("bag:"), "{said}");
    let dds = std::fs::read_to_string(out.join("dds/trials.csv")).unwrap();
    assert_eq!(dds, offline_trials(&cfg, "1", "4", &out.join("offline")));
    assert_eq!(analyze_bag(&out.join("bag"), &out.join("analysis")), dds);
}

#[test]
fn run_distributed_fails_when_its_nodes_fail() {
    assert_isolated();
    let out = std::env::temp_dir().join(format!("ii-script-fail-{}", std::process::id()));
    let run = Command::new(root().join("launch_scripts/run_distributed.sh"))
        .env("ROS_DOMAIN_ID", "105")
        .env("RUST_LOG", "warn,rustdds=error,ros2_client=off")
        .arg(root().join("config/sim2_leader_red.yaml"))
        .arg(out.join("dds"))
        .args(["-p", "runs:=1", "-p", "white.alpha:=-1"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(2), "{err}");
    assert!(err.contains("command line `-p white.alpha:=-1`") && err.contains("a node failed"), "{err}");
    assert!(!String::from_utf8_lossy(&run.stdout).contains("trials:"), "no success message");
}
