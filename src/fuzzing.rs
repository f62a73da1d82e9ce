//! Entry points for fuzzing (issue 9): every way untrusted bytes enter the tools, each taking
//! arbitrary bytes and required never to panic, hang or exhaust memory. `fuzz/` drives them
//! with libFuzzer (`launch_scripts/fuzz.sh`), and `tests/fuzz_corpora.rs` replays the kept
//! corpora through them on every test run.

use crate::interface::boundary::{SeatDiagnostics, Session};
use crate::interface::{decode, AgentAction, AgentDiagnostics, MazeLayout, TrialOutcome, WorldState};
use crate::interface::{MarkerArray, PoseStamped, StdString};
use crate::protocol::{SeatAction, SeatInput, SeatProtocol, StepState, TrialEnd};
use std::path::Path;

/// A parameter file's text: parsed, validated, and (when valid) its node parameters taken.
pub fn config_text(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(mut tree) = crate::config::ParamTree::parse(Path::new("fuzz.yaml"), text) else { return };
    let _ = <crate::config::WorldParams as crate::config::NodeParams>::take(&mut tree.clone());
    let _ = <crate::config::AgentParams as crate::config::NodeParams>::take(&mut tree);
    let _ = tree.experiment();
}

/// A command line: split at NUL bytes into arguments, parsed as ROS arguments, and its `-p`
/// overrides set on a shipped config.
pub fn ros_args(data: &[u8]) {
    let args: Vec<String> = data.split(|&b| b == 0).map(|a| String::from_utf8_lossy(a).into_owned()).collect();
    let Ok(parsed) = crate::ros_args::parse(args) else { return };
    let Ok(mut tree) = crate::config::ParamTree::parse(Path::new("base.yaml"), BASE_CONFIG) else { return };
    for (name, value) in &parsed.params {
        if tree.set(name, value, format!("-p {name}:={value}")).is_err() {
            return;
        }
    }
    let _ = tree.experiment();
}

/// A config every fuzz target can rely on (the shipped Sim 2).
pub const BASE_CONFIG: &str = include_str!("../config/sim2_leader_red.yaml");

/// One CDR message of every type, then through the wire boundary into a seat's protocol.
pub fn messages(data: &[u8]) {
    let _ = decode::<MazeLayout>(data);
    let _ = decode::<MarkerArray>(data);
    let _ = decode::<PoseStamped>(data);
    let _ = decode::<StdString>(data);
    let Ok(tree) = crate::config::ParamTree::parse(Path::new("base.yaml"), BASE_CONFIG) else { return };
    let Ok(cfg) = tree.experiment() else { return };
    let session = Session::of(&cfg.experiment);
    let mut seat = SeatProtocol::new((1, 2), 3);
    if let Ok(m) = decode::<WorldState>(data) {
        if let Ok(s) = StepState::try_from((&m, &session)) {
            seat.push(SeatInput::State(s));
        }
    }
    if let Ok(m) = decode::<TrialOutcome>(data) {
        if let Ok(e) = TrialEnd::try_from((&m, &session)) {
            seat.push(SeatInput::End(e));
        }
    }
    if let Ok(m) = decode::<AgentAction>(data) {
        let _ = SeatAction::try_from((&m, &session));
    }
    if let Ok(m) = decode::<AgentDiagnostics>(data) {
        let _ = SeatDiagnostics::try_from((&m, &session));
    }
}

/// An MCAP file's bytes, read as `analyze`, `replay` and `repair` read one.
pub fn mcap_bytes(data: &[u8]) {
    let _ = crate::bag::integrity::check(data);
    let _ = crate::bag::messages_of(data, Path::new("fuzz.mcap"));
}

/// A golden-trace file's text, loaded and (when it loads) replayed.
pub fn trace_text(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(trace) = serde_json::from_str::<crate::trace::Trace>(text) else { return };
    if trace.check().is_ok() && trace.trials.len() <= 3 {
        let _ = crate::trace::replay(&trace);
    }
}
