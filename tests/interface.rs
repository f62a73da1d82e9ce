//! The Rust message types match `msg/*.msg`: field names and order, CDR round trips, the same
//! CDR bytes as the `rosbags` Python package produces from the `.msg` text, and rejection of
//! malformed or out-of-range messages.

use interactive_inference::interface::boundary::{SeatDiagnostics, Session};
use interactive_inference::interface::parse_msg_definition as parse;
use interactive_inference::interface::{
    decode, encode, AgentAction, AgentDiagnostics, MazeLayout, RosMessage, Time, TrialOutcome, WorldState,
};
use interactive_inference::maze::Seat;
use interactive_inference::protocol::{SeatAction, StepState};
use std::path::PathBuf;

fn samples() -> (MazeLayout, WorldState, AgentAction, AgentDiagnostics, TrialOutcome) {
    let stamp = Time { sec: 1_765_000_000, nanosec: 123_456_789 };
    let layout = MazeLayout {
        stamp,
        experiment: "sim2_leader_red".into(),
        n_rows: 5,
        n_cols: 5,
        rows: [".....", ".#.#.", ".....", ".#.#.", "....."].map(String::from).to_vec(),
        red_goal: 10,
        blue_goal: 12,
        corridor: vec![7, 11, 15],
        agent_names: vec!["white".into(), "grey".into()],
        agent_starts: vec![19, 3],
    };
    let state = WorldState {
        stamp,
        run: 3,
        trial: 7,
        step: 2,
        cells: vec![15, 7],
        observed_cells: vec![15, 7],
        last_moves: vec![3, 4],
    };
    let action =
        AgentAction { stamp, agent: "grey".into(), run: 3, trial: 7, step: 2, r#move: 4, predicted_other_move: 3 };
    let mut marginal = [0.0; 25];
    marginal[13] = 0.75;
    marginal[10] = 0.25;
    let diag = AgentDiagnostics {
        stamp,
        agent: "white".into(),
        run: 3,
        trial: 7,
        step: 2,
        goal: "red".into(),
        trial_prior: [0.0, 0.0, 0.3, 0.7],
        context_belief: [0.6, 1e-7, 2e-7, 0.4 - 3e-7],
        precision: 0.5543559200962868,
        allowed_policies: vec![3, 14, 20],
        policy_values: vec![-131.74440719067573, -111.44826257159086, -192.93648051836124],
        policy_risk: vec![120.0, 100.5, 180.25],
        policy_ambiguity: vec![11.74440719067573, 10.94826257159086, 12.68648051836124],
        policy_posterior: vec![1.2993306012946556e-05, 0.999987006693987, 0.0],
        action_marginal: marginal,
        joint_action: 14,
    };
    let outcome = TrialOutcome {
        stamp,
        run: 3,
        trial: 7,
        outcome: "fail".into(),
        steps: 9,
        final_cells: vec![11, 11],
        reason: "timeout: grey".into(),
    };
    (layout, state, action, diag, outcome)
}

/// Field names in serialisation order (serde_yaml keeps insertion order).
fn field_names<T: serde::Serialize>(msg: &T) -> Vec<String> {
    match serde_yaml::to_value(msg).expect("serialises") {
        serde_yaml::Value::Mapping(m) => m.keys().map(|k| k.as_str().unwrap_or("?").to_string()).collect(),
        other => panic!("not a struct: {other:?}"),
    }
}

fn check_fields<T: RosMessage>(msg: &T) {
    let def = parse(T::MSG_TEXT).expect("msg parses");
    let names: Vec<String> = def.fields.iter().map(|f| f.name.clone()).collect();
    assert_eq!(field_names(msg), names, "{}: Rust fields differ from the .msg", T::NAME);
    assert_eq!(def.fields[0].ty, "builtin_interfaces/Time", "{}: first field is the stamp", T::NAME);
    let on_disk =
        std::fs::read_to_string(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("msg").join(format!("{}.msg", T::NAME)))
            .unwrap();
    assert_eq!(on_disk, T::MSG_TEXT);
}

#[test]
fn rust_types_have_the_fields_of_the_msg_files_in_order() {
    let (a, b, c, d, e) = samples();
    check_fields(&a);
    check_fields(&b);
    check_fields(&c);
    check_fields(&d);
    check_fields(&e);
    assert_eq!(field_names(&Time::default()), vec!["sec", "nanosec"]);
    let consts = parse(AgentAction::MSG_TEXT).unwrap().constants;
    assert_eq!(
        consts.iter().map(|(f, v)| format!("{}={v}", f.name)).collect::<Vec<_>>(),
        ["UP=1", "DOWN=2", "LEFT=3", "RIGHT=4", "WAIT=5"]
    );
    let cmake = std::fs::read_to_string(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("CMakeLists.txt")).unwrap();
    for name in [MazeLayout::NAME, WorldState::NAME, AgentAction::NAME, AgentDiagnostics::NAME, TrialOutcome::NAME] {
        assert!(cmake.contains(&format!("\"msg/{name}.msg\"")), "CMakeLists.txt does not generate {name}");
    }
}

fn round_trip<T: RosMessage + PartialEq + std::fmt::Debug>(msg: &T) -> Vec<u8> {
    let bytes = encode(msg).unwrap();
    assert_eq!(&bytes[..4], &[0, 1, 0, 0]);
    let back: T = decode(&bytes).unwrap();
    assert_eq!(&back, msg);
    bytes
}

#[test]
fn cdr_bytes_equal_those_rosbags_serialises_from_the_msg_text() {
    let (a, b, c, d, e) = samples();
    let ours = [round_trip(&a), round_trip(&b), round_trip(&c), round_trip(&d), round_trip(&e)];
    let items = serde_json::json!([
        {"type": <MazeLayout as interactive_inference::interface::TypeName>::ros_type(), "value": a},
        {"type": <WorldState as interactive_inference::interface::TypeName>::ros_type(), "value": b},
        {"type": <AgentAction as interactive_inference::interface::TypeName>::ros_type(), "value": c},
        {"type": <AgentDiagnostics as interactive_inference::interface::TypeName>::ros_type(), "value": d},
        {"type": <TrialOutcome as interactive_inference::interface::TypeName>::ros_type(), "value": e},
    ]);
    let theirs = rosbags_hex(&items);
    assert_eq!(theirs.len(), 5);
    for (i, (o, t)) in ours.iter().zip(&theirs).enumerate() {
        let hex: String = o.iter().map(|b| format!("{b:02x}")).collect();
        assert_eq!(&hex, t, "message {i}: Rust and rosbags CDR differ");
    }
}

#[test]
fn standard_types_match_rosbags_jazzy_definitions() {
    use interactive_inference::interface::{cell_pose, maze_markers, Header, PoseStamped};
    let stamp = Time { sec: 5, nanosec: 7 };
    let pose = PoseStamped { header: Header { stamp, frame_id: "maze".into() }, pose: cell_pose(2, 4) };
    let markers = maze_markers(&interactive_inference::maze::Maze::paper(), stamp);
    assert_eq!(markers.markers.len(), 1 + 2 + 21);
    assert_eq!(markers.markers[0].points.len(), 4, "four wall cells");
    let ours = [encode(&pose).unwrap(), encode(&markers).unwrap()];
    let items = serde_json::json!([
        {"type": "geometry_msgs/msg/PoseStamped", "value": pose},
        {"type": "visualization_msgs/msg/MarkerArray", "value": markers},
    ]);
    let theirs = rosbags_hex(&items);
    for (o, t) in ours.iter().zip(&theirs) {
        let hex: String = o.iter().map(|b| format!("{b:02x}")).collect();
        assert_eq!(&hex, t, "standard type CDR differs from rosbags (Jazzy)");
    }
}

/// CDR hex strings rosbags produces for `items` (type + JSON value), from msg/ and its own
/// Jazzy type store.
fn rosbags_hex(items: &serde_json::Value) -> Vec<String> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let python = std::env::var_os("II_PYTHON").map(PathBuf::from).unwrap_or_else(|| root.join(".venv/bin/python"));
    assert!(python.exists(), "{} is missing: run launch_scripts/setup.sh", python.display());
    let mut child = std::process::Command::new(&python)
        .arg(root.join("tests/peers/rosbags_cdr.py"))
        .arg(root.join("msg"))
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .expect("python starts");
    use std::io::Write;
    child.stdin.take().unwrap().write_all(items.to_string().as_bytes()).unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "rosbags failed");
    String::from_utf8(out.stdout).unwrap().lines().map(str::to_string).collect()
}

#[test]
fn malformed_bytes_are_errors_not_panics() {
    let (_, state, ..) = samples();
    let bytes = encode(&state).unwrap();
    for cut in 0..bytes.len() - 1 {
        let r: Result<WorldState, _> = decode(&bytes[..cut]);
        assert!(r.is_err() || cut >= bytes.len() - 3, "truncated at {cut} decoded");
    }
    let mut big_endian = bytes.clone();
    big_endian[1] = 0;
    assert!(decode::<WorldState>(&big_endian).is_err());
    let mut huge = bytes.clone();
    // header 0..4, stamp 4..12, run, trial, step 12..24, then the length of `cells`.
    assert_eq!(&bytes[24..28], &2u32.to_le_bytes());
    huge[24..28].copy_from_slice(&u32::MAX.to_le_bytes());
    assert!(decode::<WorldState>(&huge).is_err());
    for seed in 0..200u32 {
        let garbage: Vec<u8> = (0..64).map(|i| ((i * 31 + seed * 17) % 251) as u8).collect();
        let _ = decode::<AgentDiagnostics>(&garbage);
        let _ = decode::<MazeLayout>(&garbage);
    }
}

#[test]
fn malformed_and_out_of_range_messages_are_rejected_at_the_wire_boundary() {
    let (_, state, action, diag, _) = samples();
    let cfg = interactive_inference::config::load(
        &PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("config/sim2_leader_red.yaml"),
    )
    .unwrap();
    let session = Session::of(&cfg.experiment);
    let a = SeatAction::try_from((&action, &session)).unwrap();
    assert_eq!((a.seat, a.key.step), (Seat::Grey, 2));
    StepState::try_from((&state, &session)).unwrap();
    SeatDiagnostics::try_from((&diag, &session)).unwrap();
    let bad_actions = [
        AgentAction { agent: "black".into(), ..action.clone() },
        AgentAction { step: 0, ..action.clone() },
        AgentAction { step: 10, ..action.clone() },
        AgentAction { trial: 31, ..action.clone() },
        AgentAction { r#move: 0, ..action.clone() },
        AgentAction { r#move: 9, ..action.clone() },
        AgentAction { predicted_other_move: 6, ..action.clone() },
    ];
    for a in bad_actions {
        let err = SeatAction::try_from((&a, &session)).unwrap_err().to_string();
        assert!(err.starts_with("rejected message"), "{err}");
    }
    for s in [
        WorldState { cells: vec![22, 3], ..state.clone() },
        WorldState { cells: vec![0, 3], ..state.clone() },
        WorldState { cells: vec![3], ..state.clone() },
        WorldState { last_moves: vec![1, 7], ..state.clone() },
        WorldState { observed_cells: vec![15], ..state.clone() },
        WorldState { observed_cells: vec![15, 30], ..state.clone() },
    ] {
        assert!(StepState::try_from((&s, &session)).is_err(), "{s:?}");
    }
    let mut nan = diag.clone();
    nan.context_belief[0] = f64::NAN;
    assert!(SeatDiagnostics::try_from((&nan, &session)).is_err());
    let mut short = diag.clone();
    short.policy_values.pop();
    assert!(SeatDiagnostics::try_from((&short, &session)).is_err());
    let mut unnormalised = diag;
    unnormalised.context_belief = [0.5, 0.5, 0.5, 0.5];
    assert!(SeatDiagnostics::try_from((&unnormalised, &session)).is_err());
}

/// Every type the nodes publish or read hashes (RIHS01) as rosbags hashes it: Jazzy's standard
/// types and the project's own from `msg/` (the standard ones also equal what ROS 2 publishes,
/// checked in `interface::type_hash`'s unit tests).
#[test]
fn type_hashes_equal_those_rosbags_computes() {
    use interactive_inference::interface::type_hash::rihs01_of;
    use interactive_inference::interface::{Joy, MessageSchema, Topic, Twist, TypeName};
    let mut types: Vec<(String, String)> =
        Topic::all(&Seat::BOTH).into_iter().map(|t| (t.ros_type(), t.schema())).collect();
    types.push((Twist::ros_type(), Twist::schema()));
    types.push((Joy::ros_type(), Joy::schema()));
    types.sort();
    types.dedup();
    let ours: Vec<String> =
        types.iter().map(|(ty, schema)| format!("{ty} {}", rihs01_of(ty, schema).unwrap())).collect();
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let python = std::env::var_os("II_PYTHON").map(PathBuf::from).unwrap_or_else(|| root.join(".venv/bin/python"));
    assert!(python.exists(), "{} is missing: run launch_scripts/setup.sh", python.display());
    let out = std::process::Command::new(&python)
        .arg(root.join("tests/peers/rosbags_cdr.py"))
        .arg(root.join("msg"))
        .arg("--hashes")
        .args(types.iter().map(|(ty, _)| ty))
        .output()
        .expect("python starts");
    assert!(out.status.success(), "rosbags failed: {}", String::from_utf8_lossy(&out.stderr));
    let theirs: Vec<String> = String::from_utf8(out.stdout).unwrap().lines().map(str::to_string).collect();
    assert_eq!(ours.len(), 10, "{ours:#?}");
    assert_eq!(ours, theirs);
}
