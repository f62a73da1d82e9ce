//! The README's `launch_scripts/run_distributed.sh`, with `BAG=` set: the world, both agents
//! and a recorder as separate processes give the offline trials, and the bag analyzes to the
//! same. Runs inside the loopback-only namespace (the script's own `isolated` then nests).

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
        .args(["-p", "runs:=1", "-p", "trials:=4"])
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let said = String::from_utf8_lossy(&run.stdout);
    assert!(said.contains("bag:"), "{said}");
    let dds = std::fs::read_to_string(out.join("dds/trials.csv")).unwrap();
    assert_eq!(dds, offline_trials(&cfg, "1", "4", &out.join("offline")));
    assert_eq!(analyze_bag(&out.join("bag"), &out.join("analysis")), dds);
}
