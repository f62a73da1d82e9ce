//! A person's seat in a real browser (issue 10): `participant_node` serves the page, headless
//! Chromium (Debian's, through chromedriver and Selenium: `tests/peers/participant_browser.py`)
//! plays it as a scripted participant against a follower `agent_node` (`partner:=external`)
//! and a `world_node`. Inside the loopback-only namespace only.

mod common;

use common::dds::{assert_isolated, node, python, root, wait_for, Killer};
use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::Duration;

const CONFIG: &str = "config/sim2_leader_red.yaml";
const LOG: &str = "info,rustdds=off,ros2_client=off";

/// The participant node on `domain` with `params`, and the page's URL it printed.
fn participant(domain: u16, params: &[String]) -> (Child, String) {
    assert_isolated();
    let mut child = Command::new(env!("CARGO_BIN_EXE_participant_node"))
        .env("ROS_DOMAIN_ID", domain.to_string())
        .env("RUST_LOG", LOG)
        .arg("--ros-args")
        .arg("--params-file")
        .arg(root().join(CONFIG))
        .args(params.iter().flat_map(|p| ["-p".to_string(), p.clone()]))
        .stdout(Stdio::piped())
        .spawn()
        .expect("participant_node starts");
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap()).read_line(&mut line).unwrap();
    let url = line.trim().strip_prefix("participant page: ").expect("the node prints its page").to_string();
    assert!(url.starts_with("http://127.0.0.1:"), "the page is served on loopback by default: {url}");
    (child, url)
}

/// Runs the scripted participant; returns its JSON report.
fn play(url: &str, args: &[&str]) -> serde_json::Value {
    let out = Command::new(python())
        .arg(root().join("tests/peers/participant_browser.py"))
        .arg(url)
        .args(args)
        .output()
        .expect("the browser script runs");
    assert!(out.status.success(), "browser script: {}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).expect("the script's JSON")
}

#[test]
fn a_person_in_the_browser_leads_a_follower_to_red_through_a_reload_and_a_missed_step() {
    assert_isolated();
    let domain = 140;
    let out = std::env::temp_dir().join(format!("ii-browser-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    std::fs::create_dir_all(out.join("shots")).unwrap();
    let base = ["runs:=1", "trials:=10", "step_timeout:=3.0"].map(String::from);
    let with = |extra: &[String]| base.iter().cloned().chain(extra.iter().cloned()).collect::<Vec<_>>();
    let cfg = root().join(CONFIG);
    let (person, url) = participant(domain, &with(&["seat:=white".into(), "http_port:=0".into()]));
    let mut nodes = Killer(vec![
        person,
        node(
            env!("CARGO_BIN_EXE_agent_node"),
            domain,
            &cfg,
            &with(&["seat:=grey".into(), "partner:=external".into()]),
            LOG,
            false,
        ),
        node(
            env!("CARGO_BIN_EXE_world_node"),
            domain,
            &cfg,
            &with(&[format!("out:={}", out.join("world").display())]),
            LOG,
            false,
        ),
    ]);
    // The leader's legible path to red (the long one, away from the blue button), a reload in
    // trial 2 and step 2 of trial 4 left unanswered.
    let shots = out.join("shots");
    let report = play(
        &url,
        &["--trials", "10", "--reload-at", "2:2", "--skip", "4:2", "--screenshots", shots.to_str().unwrap()],
    );
    for n in nodes.0.iter_mut() {
        assert!(wait_for(n, Duration::from_secs(60)).success());
    }
    assert_eq!(report["reloaded"], true);
    let outcomes = std::fs::read_to_string(out.join("world/outcomes.csv")).unwrap();
    let rows: Vec<Vec<&str>> = outcomes.lines().skip(1).map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 10, "{outcomes}");
    let red = rows.iter().filter(|r| r[2] == "red").count();
    assert!(red >= 8, "the follower reached red in {red} of 10 trials:\n{outcomes}");
    assert_eq!(rows[3][4], "timeout: white", "the unanswered step is a recorded timeout:\n{outcomes}");
    // The reload lost and doubled nothing: trial 2 was played to red in the legible 5 steps.
    assert_eq!((rows[1][2], rows[1][3]), ("red", "5"), "{outcomes}");
    // What the person saw: a result for every trial, as the page says it.
    let seen = report["trials"].as_array().unwrap();
    assert_eq!(seen.len(), 10, "{report}");
    assert!(seen[0]["result"].as_str().unwrap().starts_with("Success"), "{report}");
    assert!(seen[3]["result"].as_str().unwrap().contains("timeout: white"), "{report}");
    for shot in ["instructions", "move", "result"] {
        let png = std::fs::read(shots.join(format!("{shot}.png"))).unwrap();
        assert!(png.starts_with(b"\x89PNG") && png.len() > 10_000, "{shot}.png");
    }
    if let Ok(dir) = std::env::var("II_SCREENSHOTS") {
        for shot in ["instructions", "move", "result"] {
            std::fs::copy(shots.join(format!("{shot}.png")), Path::new(&dir).join(format!("participant_{shot}.png")))
                .unwrap();
        }
    }
}
