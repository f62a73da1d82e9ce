//! Participant latency benchmark (issue 10; not a timed test): a person's seat in headless
//! Chromium (`tests/peers/participant_browser.py`) leads a follower `agent_node`
//! (`partner:=external`) through a `world_node`, 20 trials per round. The page measures each
//! recorded move from the key press to the frame that draws the next state (the partner's
//! move with it): WebSocket to the participant node, DDS to the world, the agent's decision,
//! and back. Prints the median, p99 and max per round. Opens DDS participants and a web
//! server, so it refuses to run outside a loopback-only namespace:
//! `launch_scripts/isolated cargo bench --bench participant_latency`.

use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};

const TRIALS: &str = "20";

fn main() {
    if !interactive_inference::nodes::only_loopback() {
        eprintln!("refusing to open DDS participants and a web server: run under launch_scripts/isolated");
        std::process::exit(2);
    }
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let config = root.join("config/sim2_leader_red.yaml");
    let python = std::env::var_os("II_PYTHON").map_or_else(|| root.join(".venv/bin/python"), Into::into);
    for round in 1..=3 {
        let domain = (95 + round).to_string();
        let spawn = |bin: &str, extra: &[&str], stdout: Stdio| {
            Command::new(bin)
                .env("ROS_DOMAIN_ID", &domain)
                .env("RUST_LOG", "error,rustdds=off,ros2_client=off")
                .args(["--ros-args", "--params-file"])
                .arg(&config)
                .args(["-p", "runs:=1", "-p", &format!("trials:={TRIALS}")])
                .args(extra.iter().flat_map(|e| ["-p", e]))
                .stdout(stdout)
                .spawn()
                .expect("node starts")
        };
        let mut person = spawn(
            env!("CARGO_BIN_EXE_participant_node"),
            &["seat:=white", "http_port:=0", "practice_trials:=0"],
            Stdio::piped(),
        );
        let mut line = String::new();
        BufReader::new(person.stdout.take().expect("stdout")).read_line(&mut line).expect("the page's address");
        let url = line.trim().strip_prefix("participant page: ").expect("the node prints its page").to_string();
        let mut others = [
            spawn(env!("CARGO_BIN_EXE_agent_node"), &["seat:=grey", "partner:=external"], Stdio::null()),
            spawn(env!("CARGO_BIN_EXE_world_node"), &[], Stdio::null()),
        ];
        let out = Command::new(&python)
            .arg(root.join("tests/peers/participant_browser.py"))
            .arg(&url)
            .args(["--trials", TRIALS])
            .output()
            .expect("the browser script runs");
        for n in others.iter_mut().chain([&mut person]) {
            let _ = n.wait();
        }
        assert!(out.status.success(), "browser script: {}", String::from_utf8_lossy(&out.stderr));
        let report: serde_json::Value = serde_json::from_slice(&out.stdout).expect("the script's JSON");
        let mut ms: Vec<f64> = report["latencies_ms"]
            .as_array()
            .expect("latencies")
            .iter()
            .filter_map(serde_json::Value::as_f64)
            .collect();
        ms.sort_by(f64::total_cmp);
        let at = |q: f64| ms[((ms.len() as f64 * q).ceil() as usize).clamp(1, ms.len()) - 1];
        println!(
            "round {round}: {} moves: key press to next state drawn: median {:.1} ms, p99 {:.1} ms, max {:.1} ms",
            ms.len(),
            at(0.5),
            at(0.99),
            ms[ms.len() - 1]
        );
    }
}
