//! The DDS stacks ROS 2 ships, against the Rust nodes (issue 11, items 1 and 2): a Cyclone DDS
//! 0.10 C peer (rmw_cyclonedds' series) and a Fast DDS 2.9 C++ peer (rmw_fastrtps' library),
//! both built by `launch_scripts/build_peers.sh` from Debian's packages with types from the
//! project's own IDL. Each observes every topic of a session, with the values checked against
//! the world's `trials.csv`, and takes a seat. Then the documented observer usage (start the
//! observer, then the session with `-p observers:=1`) is repeated 30 times per peer, the pip
//! Cyclone peer included, and no sample may be lost. Inside the loopback-only namespace only.

mod common;

use common::dds::{assert_isolated, finish, p, peer_of, root, Killer, PeerKind};
use serde_json::Value;
use std::path::Path;
use std::process::Child;
use std::time::Duration;

/// The observer is up before the session starts, as README's observer usage says.
const OBSERVER_LEAD: Duration = Duration::from_millis(1000);

/// One session at a time in this file: the sessions then run as a user runs them, not with
/// six others on two cores.
static ONE_SESSION: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn one_session() -> std::sync::MutexGuard<'static, ()> {
    ONE_SESSION.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

fn rust_node(bin: &str, domain: u16, params: &[String]) -> Child {
    let config = root().join("config/sim2_leader_red.yaml");
    common::dds::node(bin, domain, &config, params, "warn,rustdds=error,ros2_client=off", false)
}

/// One session of `trials` trials watched by an observer of `kind`: the observer's summary and
/// the world's `trials.csv`.
fn observed_session(kind: PeerKind, domain: u16, trials: usize, out: &Path) -> (Value, String) {
    assert_isolated();
    let _one = one_session();
    let n = trials.to_string();
    let mut all = Killer(vec![peer_of(kind, domain, &["observe", "--trials", &n, "--timeout", "60"])]);
    std::thread::sleep(OBSERVER_LEAD);
    let common = [p("runs:=1"), format!("trials:={trials}"), p("observers:=1")];
    for seat in ["white", "grey"] {
        let mut params = common.to_vec();
        params.push(format!("seat:={seat}"));
        all.0.push(rust_node(env!("CARGO_BIN_EXE_agent_node"), domain, &params));
    }
    let mut world = common.to_vec();
    world.push(format!("out:={}", out.display()));
    all.0.push(rust_node(env!("CARGO_BIN_EXE_world_node"), domain, &world));
    let summary = finish(&mut all.0[0], Duration::from_secs(90));
    for c in all.0.iter_mut().skip(1) {
        finish(c, Duration::from_secs(60));
    }
    let v: Value = serde_json::from_str(summary.trim()).unwrap_or_else(|e| panic!("observer JSON: {e}: {summary}"));
    let csv = std::fs::read_to_string(out.join("trials.csv")).expect("trials.csv");
    (v, csv)
}

/// What the observer lost or got wrong, compared with `trials.csv` (empty when nothing).
fn losses(v: &Value, csv: &str, trials: u64) -> Vec<String> {
    let rows: Vec<Vec<&str>> = csv.lines().skip(1).map(|l| l.split(',').collect()).collect();
    let steps: u64 = rows.iter().filter_map(|r| r.get(3)?.parse::<u64>().ok()).sum();
    let c = &v["counts"];
    let expected = [
        ("maze/layout", 1),
        ("maze/markers", 1),
        ("world/parameters", 1),
        ("world/state", steps),
        ("agents/action", 2 * steps),
        ("agents/white/diagnostics", steps),
        ("agents/grey/diagnostics", steps),
        ("agents/white/pose", steps),
        ("agents/grey/pose", steps),
        ("world/outcome", trials),
    ];
    let mut wrong: Vec<String> = expected
        .iter()
        .filter(|(topic, n)| c[*topic].as_u64() != Some(*n))
        .map(|(topic, n)| format!("{topic}: {} of {n}", c[*topic]))
        .collect();
    let outcomes = v["outcomes"].as_array().cloned().unwrap_or_default();
    let seen: Vec<&str> = outcomes.iter().map(|o| o["outcome"].as_str().unwrap_or("")).collect();
    let recorded: Vec<&str> = rows.iter().map(|r| r[2]).collect();
    if seen != recorded {
        wrong.push(format!("outcomes {seen:?}, trials.csv {recorded:?}"));
    }
    // The native peers also rebuild each seat's path from the states and the outcome: trials.csv
    // holds its first min(steps + 1, horizon) cells.
    for (o, row) in outcomes.iter().zip(&rows) {
        let Some(paths) = o["paths"].as_array() else { continue };
        for (seat, (path, recorded)) in paths.iter().zip([row[4], row[5]]).enumerate() {
            let path = path.as_str().unwrap_or("");
            if !path.starts_with(recorded) || recorded.split('-').count() < row[3].parse::<usize>().unwrap_or(0) {
                wrong.push(format!("trial {}: seat {seat} path {path}, trials.csv {recorded}", row[1]));
            }
        }
    }
    wrong
}

fn observer_decodes_every_topic(kind: PeerKind, domain: u16) {
    let out = std::env::temp_dir().join(format!("ii-native-obs-{domain}-{}", std::process::id()));
    let (v, csv) = observed_session(kind, domain, 6, &out);
    assert_eq!(losses(&v, &csv, 6), Vec::<String>::new(), "{v}");
    assert_eq!(v["layout"]["experiment"], "sim2_leader_red", "{v}");
    assert_eq!(v["layout"]["rows"][1], ".#.#.", "{v}");
    assert_eq!((v["layout"]["red"].as_u64(), v["layout"]["blue"].as_u64()), (Some(10), Some(12)), "{v}");
    assert_eq!(v["markers"], 24, "walls, two buttons and 21 cell labels: {v}");
    assert_eq!(v["beliefs_ok"], true, "{v}");
    let parameters: Value = serde_json::from_str(v["parameters"].as_str().expect("parameters text")).expect("JSON");
    assert_eq!(parameters["seed"], 100, "{parameters}");
    assert_eq!(parameters["config"]["experiment"], "sim2_leader_red");
}

#[test]
fn a_cyclone_c_observer_decodes_every_topic_with_the_values_of_trials_csv() {
    observer_decodes_every_topic(PeerKind::CycloneC, 161);
}

#[test]
fn a_fast_dds_observer_decodes_every_topic_with_the_values_of_trials_csv() {
    observer_decodes_every_topic(PeerKind::FastDds, 162);
}

/// The peer walks the perimeter route to red in the white seat; the grey agent must follow.
fn peer_takes_the_white_seat(kind: PeerKind, domain: u16) {
    let _one = one_session();
    common::dds::peer_takes_the_white_seat(kind, domain, OBSERVER_LEAD);
}

#[test]
fn a_cyclone_c_peer_takes_the_white_seat_and_the_grey_agent_follows_it_to_red() {
    peer_takes_the_white_seat(PeerKind::CycloneC, 163);
}

#[test]
fn a_fast_dds_peer_takes_the_white_seat_and_the_grey_agent_follows_it_to_red() {
    peer_takes_the_white_seat(PeerKind::FastDds, 164);
}

const REPEATS: usize = 30;

/// The documented observer usage, [`REPEATS`] times: every session must reach the observer whole.
fn announced_observer_loses_nothing(kind: PeerKind, domain: u16) {
    let mut lossy = Vec::new();
    for run in 0..REPEATS {
        let out = std::env::temp_dir().join(format!("ii-native-rep-{domain}-{run}-{}", std::process::id()));
        let (v, csv) = observed_session(kind, domain, 3, &out);
        let lost = losses(&v, &csv, 3);
        if !lost.is_empty() {
            lossy.push(format!("session {}: {}", run + 1, lost.join("; ")));
        }
        let _ = std::fs::remove_dir_all(&out);
    }
    eprintln!("{kind:?}: {} of {REPEATS} sessions reached the observer whole", REPEATS - lossy.len());
    assert!(lossy.is_empty(), "{kind:?} lost samples:\n{}", lossy.join("\n"));
}

#[test]
fn a_pip_cyclone_observer_loses_nothing_in_30_sessions() {
    announced_observer_loses_nothing(PeerKind::PythonCyclone, 165);
}

#[test]
fn a_cyclone_c_observer_loses_nothing_in_30_sessions() {
    announced_observer_loses_nothing(PeerKind::CycloneC, 166);
}

#[test]
fn a_fast_dds_observer_loses_nothing_in_30_sessions() {
    announced_observer_loses_nothing(PeerKind::FastDds, 167);
}
