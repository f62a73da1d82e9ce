//! The experimenter's live view (issue 10): `live_view_node` serves every topic of a session
//! over the Foxglove WebSocket protocol (the official `foxglove` SDK); a protocol client
//! (`tests/peers/foxglove_client.py`) connects as the Foxglove app does, subscribes to every
//! channel and decodes each message with its `ros2msg` schema. Inside the loopback namespace.

mod common;

use common::dds::{assert_isolated, node, python, root, wait_for, Killer};
use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::time::Duration;

const CONFIG: &str = "config/sim2_leader_red.yaml";
const LOG: &str = "info,rustdds=off,ros2_client=off";
const TRIALS: usize = 4;

#[test]
fn a_foxglove_client_subscribes_to_every_channel_and_decodes_every_message() {
    assert_isolated();
    let domain = 151;
    let out = std::env::temp_dir().join(format!("ii-live-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let cfg = root().join(CONFIG);
    let base = ["runs:=1".to_string(), format!("trials:={TRIALS}"), "observers:=1".into()];
    let with = |extra: &[&str]| base.iter().cloned().chain(extra.iter().map(|s| s.to_string())).collect::<Vec<_>>();
    let mut view = Command::new(env!("CARGO_BIN_EXE_live_view_node"))
        .env("ROS_DOMAIN_ID", domain.to_string())
        .env("RUST_LOG", LOG)
        .args(["--ros-args", "--params-file"])
        .arg(&cfg)
        .args(with(&["port:=0"]).iter().flat_map(|p| ["-p".to_string(), p.clone()]))
        .stdout(Stdio::piped())
        .spawn()
        .expect("live_view_node starts");
    let mut line = String::new();
    BufReader::new(view.stdout.take().unwrap()).read_line(&mut line).unwrap();
    let url = line.trim().strip_prefix("live view: ").expect("the node prints its address").to_string();
    assert!(url.starts_with("ws://127.0.0.1:"), "loopback by default: {url}");
    let client = Command::new(python())
        .arg(root().join("tests/peers/foxglove_client.py"))
        .arg(&url)
        .args(["--outcomes", &TRIALS.to_string(), "--timeout", "120"])
        .stdout(Stdio::piped())
        .spawn()
        .expect("the Foxglove client starts");
    // The client is connected before the world starts: it must see every step.
    std::thread::sleep(Duration::from_secs(1));
    let world_out = format!("out:={}", out.join("world").display());
    let mut nodes = Killer(vec![
        view,
        node(env!("CARGO_BIN_EXE_agent_node"), domain, &cfg, &with(&["seat:=white"]), LOG, false),
        node(env!("CARGO_BIN_EXE_agent_node"), domain, &cfg, &with(&["seat:=grey"]), LOG, false),
        node(env!("CARGO_BIN_EXE_world_node"), domain, &cfg, &with(&[&world_out]), LOG, false),
    ]);
    let report = client.wait_with_output().unwrap();
    assert!(report.status.success(), "the client failed");
    for n in nodes.0.iter_mut() {
        assert!(wait_for(n, Duration::from_secs(60)).success());
    }
    let report: serde_json::Value = serde_json::from_slice(&report.stdout).expect("the client's JSON");
    // The official SDK negotiates the protocol by its current name (decision 0021).
    assert_eq!(report["subprotocol"], "foxglove.sdk.v1", "{report}");
    let channels = report["channels"].as_object().unwrap();
    let topics = [
        "/maze/layout",
        "/maze/markers",
        "/world/parameters",
        "/world/state",
        "/agents/action",
        "/agents/white/diagnostics",
        "/agents/grey/diagnostics",
        "/agents/white/pose",
        "/agents/grey/pose",
        "/world/outcome",
    ];
    assert_eq!(channels.len(), topics.len(), "{report}");
    for t in topics {
        let ch = &channels[t];
        assert_eq!((ch["encoding"].as_str(), ch["schema_encoding"].as_str()), (Some("cdr"), Some("ros2msg")), "{t}");
        assert!(ch["messages"].as_u64().unwrap() >= 1, "{t}: no message decoded: {report}");
    }
    assert_eq!(channels["/agents/white/pose"]["schema"], "geometry_msgs/msg/PoseStamped");
    assert_eq!(channels["/maze/markers"]["schema"], "visualization_msgs/msg/MarkerArray");
    // The outcomes the client decoded are the world's.
    let outcomes = std::fs::read_to_string(out.join("world/outcomes.csv")).unwrap();
    let recorded: Vec<Vec<&str>> = outcomes.lines().skip(1).map(|l| l.split(',').collect()).collect();
    let seen = report["outcomes"].as_array().unwrap();
    assert_eq!(seen.len(), TRIALS, "{report}");
    for (s, r) in seen.iter().zip(&recorded) {
        assert_eq!((s[1].to_string(), s[2].as_str().unwrap(), s[3].to_string()), (r[1].into(), r[2], r[3].into()));
    }
    // Both agents' beliefs: distributions over the four contexts.
    for agent in ["white", "grey"] {
        let b: Vec<f64> =
            report["context_beliefs"][agent].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
        assert_eq!(b.len(), 4);
        assert!((b.iter().sum::<f64>() - 1.0).abs() < 1e-6, "{agent}: {b:?}");
    }
}

/// The shipped Foxglove layout names only topics the live view serves, and its plot paths name
/// fields of their messages (with indices in range).
#[test]
fn the_shipped_foxglove_layout_names_served_topics_and_real_fields() {
    use interactive_inference::interface::topics::Topic;
    use interactive_inference::maze::Seat;
    let layout: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("docs/foxglove/interactive_inference.json")).unwrap(),
    )
    .unwrap();
    let served: Vec<String> = Topic::all(&[Seat::White, Seat::Grey]).into_iter().map(Topic::absolute).collect();
    let panels = layout["configById"].as_object().unwrap();
    let mut named = Vec::new();
    for (id, panel) in panels {
        if let Some(topics) = panel["topics"].as_object() {
            named.extend(topics.keys().cloned());
        }
        if let Some(path) = panel["topicPath"].as_str() {
            named.push(path.to_string());
        }
        for p in panel["paths"].as_array().into_iter().flatten() {
            let value = p["value"].as_str().unwrap();
            let (topic, field) = value.split_once('.').unwrap();
            let (name, index) = field.trim_end_matches(']').split_once('[').unwrap();
            let msg = std::fs::read_to_string(root().join("msg/AgentDiagnostics.msg")).unwrap();
            assert!(topic.ends_with("/diagnostics"), "{id}: {value}");
            assert!(msg.contains(&format!("float64[4] {name} ")), "{id}: {name} is not a float64[4] field");
            assert!(index.parse::<usize>().unwrap() < 4, "{id}: {value}");
            named.push(topic.to_string());
        }
    }
    assert!(named.len() >= 5, "{named:?}");
    for t in &named {
        assert!(served.contains(t), "the layout names {t}, which the live view does not serve");
    }
    let layout_ids = layout["layout"].to_string();
    for id in panels.keys() {
        assert!(layout_ids.contains(id.as_str()), "panel {id} is not placed in the layout");
    }
}
