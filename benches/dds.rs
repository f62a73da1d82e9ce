//! DDS benchmark (not a timed test): world + two agent nodes as processes, Sim 2, 1 run × 30
//! trials. Prints the world's step round trip (state out, both actions back) and the wall time
//! of the run after discovery. Opens DDS participants, so it refuses to run outside a
//! loopback-only namespace: `launch_scripts/isolated cargo bench --bench dds`.

use std::process::{Command, Stdio};

fn main() {
    if !interactive_inference::nodes::only_loopback() {
        eprintln!("refusing to open DDS participants: run under launch_scripts/isolated");
        std::process::exit(2);
    }
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let config = root.join("config/sim2_leader_red.yaml");
    for (i, round) in (1..=3).enumerate() {
        let out = std::env::temp_dir().join(format!("ii-bench-dds-{}-{round}", std::process::id()));
        let domain = (90 + i).to_string();
        let spawn = |bin: &str, extra: &[String]| {
            Command::new(bin)
                .env("ROS_DOMAIN_ID", &domain)
                .env("RUST_LOG", "error,rustdds=off,ros2_client=off")
                .args(["--ros-args", "--params-file"])
                .arg(&config)
                .args(["-p", "runs:=1"])
                .args(extra.iter().flat_map(|e| ["-p".to_string(), e.clone()]))
                .stdout(Stdio::null())
                .spawn()
                .expect("node starts")
        };
        let mut agents = [
            spawn(env!("CARGO_BIN_EXE_agent_node"), &["seat:=white".into()]),
            spawn(env!("CARGO_BIN_EXE_agent_node"), &["seat:=grey".into()]),
        ];
        let status =
            spawn(env!("CARGO_BIN_EXE_world_node"), &[format!("out:={}", out.display())]).wait().expect("world runs");
        for a in &mut agents {
            let _ = a.wait();
        }
        assert!(status.success(), "world failed");
        let timing = std::fs::read_to_string(out.join("timing.txt")).expect("timing.txt");
        println!("round {round}: {}", timing.replace('\n', "  "));
    }
}
