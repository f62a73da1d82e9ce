//! World node + two agent nodes as separate processes over DDS produce exactly the trials of the
//! offline `simulate` for the same config and seed (issue 3 item 5). DDS tests run only inside
//! a loopback-only network namespace (`launch_scripts/isolated`) and check it first.

mod common;

use common::dds::{assert_isolated, finish, node, offline_trials, root, Killer};
use std::time::{Duration, Instant};

const LOG: &str = "warn,rustdds=error,ros2_client=off";

fn distributed_equals_offline(config: &str, domain: u16, runs: &str, trials: &str) {
    assert_isolated();
    let cfg = root().join("config").join(config);
    let out = std::env::temp_dir().join(format!("ii-dds-{}-{domain}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let (r, t) = (format!("runs:={runs}"), format!("trials:={trials}"));
    let start = Instant::now();
    let mut nodes = Killer(vec![
        node(env!("CARGO_BIN_EXE_agent_node"), domain, &cfg, &[r.clone(), t.clone(), "seat:=white".into()], LOG, false),
        node(env!("CARGO_BIN_EXE_agent_node"), domain, &cfg, &[r.clone(), t.clone(), "seat:=grey".into()], LOG, false),
        node(
            env!("CARGO_BIN_EXE_world_node"),
            domain,
            &cfg,
            &[r, t, format!("out:={}", out.join("dds").display())],
            LOG,
            false,
        ),
    ]);
    for n in &mut nodes.0 {
        finish(n, Duration::from_secs(120));
    }
    eprintln!("{config}: {runs} runs x {trials} trials over DDS in {:?}", start.elapsed());
    let off = offline_trials(&cfg, runs, trials, &out.join("offline"));
    // Every column: outcomes and paths from the world, beliefs, KL, P(long) and plan values
    // from the agents' diagnostics; byte for byte.
    let dds = std::fs::read_to_string(out.join("dds/trials.csv")).expect("the world wrote trials.csv");
    assert!(dds.lines().count() > 1);
    for (a, b) in dds.lines().zip(off.lines()) {
        assert_eq!(a, b, "distributed and offline trials differ");
    }
    assert_eq!(dds, off);
    let off: Vec<&str> = off.lines().collect();
    let outcomes: std::collections::BTreeSet<&str> =
        off.iter().skip(1).map(|l| l.split(',').nth(2).unwrap_or("")).collect();
    eprintln!("{config}: outcomes {outcomes:?}");
}

#[test]
fn leader_follower_over_dds_equals_offline() {
    distributed_equals_offline("sim2_leader_red.yaml", 61, "3", "8");
}

#[test]
fn leaderless_over_dds_equals_offline() {
    distributed_equals_offline("sim1_leaderless.yaml", 62, "2", "8");
}
