//! World node + two agent nodes as separate processes over DDS produce exactly the trials of the
//! offline `simulate` for the same config and seed (issue 3 item 5). DDS tests run only inside
//! a loopback-only network namespace (`launch_scripts/isolated`) and check it first.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

fn assert_isolated() {
    assert!(
        interactive_inference::nodes::only_loopback(),
        "refusing to open a DDS participant: interfaces other than lo are visible; run the tests under launch_scripts/isolated"
    );
}

struct Killer(Vec<Child>);

impl Drop for Killer {
    fn drop(&mut self) {
        for c in &mut self.0 {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn node(bin: &str, domain: u16, config: &Path, extra: &[&str]) -> Child {
    Command::new(bin)
        .env("ROS_DOMAIN_ID", domain.to_string())
        .env("RUST_LOG", "warn,rustdds=error,ros2_client=off")
        .arg("--ros-args")
        .arg("--params-file")
        .arg(config)
        .args(extra.iter().flat_map(|p| ["-p", p]))
        .stdout(Stdio::null())
        .spawn()
        .expect("node starts")
}

fn wait_all(children: &mut Killer, limit: Duration) {
    let deadline = Instant::now() + limit;
    for c in &mut children.0 {
        loop {
            if let Some(status) = c.try_wait().expect("wait") {
                assert!(status.success(), "a node exited with {status}");
                break;
            }
            assert!(Instant::now() < deadline, "the distributed run did not finish in {limit:?}");
            std::thread::sleep(Duration::from_millis(20));
        }
    }
}

fn distributed_equals_offline(config: &str, domain: u16, runs: &str, trials: &str) {
    assert_isolated();
    let cfg = root().join("config").join(config);
    let out = std::env::temp_dir().join(format!("ii-dds-{}-{domain}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let (r, t) = (format!("runs:={runs}"), format!("trials:={trials}"));
    let start = Instant::now();
    let mut nodes = Killer(vec![
        node(env!("CARGO_BIN_EXE_agent_node"), domain, &cfg, &[&r, &t, "seat:=white"]),
        node(env!("CARGO_BIN_EXE_agent_node"), domain, &cfg, &[&r, &t, "seat:=grey"]),
        node(env!("CARGO_BIN_EXE_world_node"), domain, &cfg, &[&r, &t, &format!("out:={}", out.join("dds").display())]),
    ]);
    wait_all(&mut nodes, Duration::from_secs(120));
    eprintln!("{config}: {runs} runs x {trials} trials over DDS in {:?}", start.elapsed());
    let offline = out.join("offline");
    let status = Command::new(env!("CARGO_BIN_EXE_interactive_inference"))
        .env("RUST_LOG", "warn")
        .args(["simulate", "--runs", runs, "--trials", trials, "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&offline)
        .status()
        .unwrap();
    assert!(status.success());
    // Every column: outcomes and paths from the world, beliefs, KL, P(long) and plan values
    // from the agents' diagnostics; byte for byte.
    let dds = std::fs::read_to_string(out.join("dds/trials.csv")).expect("the world wrote trials.csv");
    let off = std::fs::read_to_string(offline.join("trials.csv")).unwrap();
    assert!(dds.lines().count() > 1);
    for (a, b) in dds.lines().zip(off.lines()) {
        assert_eq!(a, b, "distributed and offline trials differ");
    }
    assert_eq!(dds, off);
    let off: Vec<&str> = off.lines().collect();
    let outcomes: std::collections::BTreeSet<&str> = off.iter().skip(1).map(|l| l.split(',').nth(2).unwrap_or("")).collect();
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
