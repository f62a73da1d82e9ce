//! `replay BAG` over DDS (issue 4 item 3): a recorded leader's actions, replayed as the white
//! seat against a live grey agent, reproduce the recorded session; against a new kind of grey
//! agent they still drive every trial to an outcome; a republished bag re-recorded is the same
//! bag, at the recorded pace; another tool's bag is republished without any experiment, a type
//! this package does not know passed through as recorded. Isolated namespace only, each test on
//! its own domain.

mod common;

use common::dds::{analyze_bag, assert_isolated, finish, node, peer, python, read_bag, root, wait_for, Killer};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::Duration;

const LOG: &str = "warn,rustdds=error,ros2_client=off";
const CONFIG: &str = "config/sim2_leader_red.yaml";

fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ii-replay-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// An offline run of 1 × `trials` written as trials.csv and as a bag.
fn offline(dir: &Path, trials: &str) -> (String, PathBuf) {
    let bag = dir.join("bag");
    let status = Command::new(env!("CARGO_BIN_EXE_interactive_inference"))
        .env("RUST_LOG", "warn")
        .args(["simulate", "--runs", "1", "--trials", trials, "--config"])
        .arg(root().join(CONFIG))
        .arg("--out")
        .arg(dir.join("offline"))
        .arg("--bag")
        .arg(&bag)
        .status()
        .unwrap();
    assert!(status.success());
    (std::fs::read_to_string(dir.join("offline/trials.csv")).unwrap(), bag)
}

fn replay(domain: u16, bag: &Path, args: &[&str]) -> Child {
    assert_isolated();
    Command::new(env!("CARGO_BIN_EXE_interactive_inference"))
        .env("ROS_DOMAIN_ID", domain.to_string())
        .env("RUST_LOG", LOG)
        .arg("replay")
        .arg(bag)
        .args(args)
        .stdout(Stdio::piped())
        .spawn()
        .expect("replay starts")
}

/// The columns of trials.csv that the world and the grey agent produce (the replayed white
/// participant publishes no beliefs).
fn world_and_grey_columns(csv: &str) -> Vec<Vec<String>> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let keep: Vec<usize> = header
        .iter()
        .enumerate()
        .filter(|(_, h)| {
            ["run", "trial", "outcome", "t_end", "white_path", "white_class", "white_perimeter"].contains(h)
                || h.starts_with("grey_")
        })
        .map(|(i, _)| i)
        .collect();
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            keep.iter().map(|&i| f[i].to_string()).collect()
        })
        .collect()
}

fn read(bag: &Path) -> serde_json::Value {
    let mut v = read_bag(bag);
    // The recorder drains topic by topic, so messages of different topics may interleave
    // differently from the original: where a list mixes the seats' topics, compare each seat's
    // messages in their order (a stable sort by seat) or as sets.
    for reader in ["rosbags", "mcap"] {
        if let Some(list) = v[reader]["first_steps"].as_array_mut() {
            list.sort_by_key(|x| x.to_string());
        }
        if let Some(list) = v[reader]["poses"].as_array_mut() {
            list.sort_by_key(|x| x[0].to_string());
        }
    }
    v
}

fn duration_ns(bag: &Path) -> u64 {
    let meta: serde_yaml::Value =
        serde_yaml::from_str(&std::fs::read_to_string(bag.join("metadata.yaml")).unwrap()).unwrap();
    meta["rosbag2_bagfile_information"]["duration"]["nanoseconds"].as_u64().unwrap()
}

#[test]
fn a_recorded_leader_replayed_against_the_same_live_follower_reproduces_the_session() {
    assert_isolated();
    let dir = scratch("same");
    let (recorded, bag) = offline(&dir, "6");
    let cfg = root().join(CONFIG);
    let base = ["runs:=1", "trials:=6"].map(String::from);
    let with = |extra: &[String]| base.iter().cloned().chain(extra.iter().cloned()).collect::<Vec<_>>();
    let domain = 97;
    let mut nodes = Killer(vec![
        replay(domain, &bag, &["--seat", "white"]),
        node(
            env!("CARGO_BIN_EXE_agent_node"),
            domain,
            &cfg,
            &with(&["seat:=grey".into(), "observers:=1".into()]),
            LOG,
            false,
        ),
        node(
            env!("CARGO_BIN_EXE_recorder_node"),
            domain,
            &cfg,
            &with(&[format!("out:={}", dir.join("live_bag").display())]),
            LOG,
            false,
        ),
        node(
            env!("CARGO_BIN_EXE_world_node"),
            domain,
            &cfg,
            &with(&["observers:=1".into(), format!("out:={}", dir.join("world").display())]),
            LOG,
            false,
        ),
    ]);
    let said = finish(&mut nodes.0[0], Duration::from_secs(90));
    for n in nodes.0.iter_mut().skip(1) {
        finish(n, Duration::from_secs(90));
    }
    let live = std::fs::read_to_string(dir.join("world/trials.csv")).expect("the world wrote trials.csv");
    // The same world draws, the same follower draws, the same leader moves: the same trials,
    // outcome for outcome, path for path, and the follower's beliefs value for value.
    assert_eq!(world_and_grey_columns(&live), world_and_grey_columns(&recorded));
    assert_eq!(live.lines().count(), 7);
    let steps: usize = recorded.lines().skip(1).map(|l| l.split(',').nth(3).unwrap().parse::<usize>().unwrap()).sum();
    assert_eq!(said.trim(), format!("white: played {steps} recorded actions and 0 waits over 6 trials"));
    // The session with the replayed participant, recorded: analyze equals the world.
    assert_eq!(analyze_bag(&dir.join("live_bag"), &dir.join("analysis")), live);
}

#[test]
fn a_recorded_leader_replayed_against_a_new_follower_drives_every_trial_to_an_outcome() {
    assert_isolated();
    let dir = scratch("new");
    let (recorded, bag) = offline(&dir, "8");
    let cfg = root().join(CONFIG);
    let base = ["runs:=1", "trials:=8"].map(String::from);
    let with = |extra: &[&str]| base.iter().cloned().chain(extra.iter().map(|s| s.to_string())).collect::<Vec<_>>();
    let domain = 98;
    // A follower the recording never met: re-planning at every step, on another seed.
    let mut nodes = Killer(vec![
        replay(domain, &bag, &["--seat", "white"]),
        node(
            env!("CARGO_BIN_EXE_agent_node"),
            domain,
            &cfg,
            &with(&["seat:=grey", "partner:=external", "seed:=77"]),
            LOG,
            false,
        ),
        node(
            env!("CARGO_BIN_EXE_world_node"),
            domain,
            &cfg,
            &with(&[&format!("out:={}", dir.join("world").display())]),
            LOG,
            false,
        ),
    ]);
    let said = finish(&mut nodes.0[0], Duration::from_secs(90));
    for n in nodes.0.iter_mut().skip(1) {
        finish(n, Duration::from_secs(90));
    }
    assert!(said.contains("over 8 trials"), "{said}");
    let live = std::fs::read_to_string(dir.join("world/outcomes.csv")).unwrap();
    eprintln!("recorded:\n{recorded}\nlive outcomes:\n{live}");
    let trials = std::fs::read_to_string(dir.join("world/trials.csv")).unwrap();
    let rows = world_and_grey_columns(&trials);
    assert_eq!(rows.len(), 8);
    for r in &rows {
        assert!(["red", "blue", "fail"].contains(&r[2].as_str()), "{r:?}");
    }
    assert!(!live.contains("timeout"), "the replayed seat answered every step: {live}");
}

#[test]
fn a_republished_bag_rerecorded_is_the_same_bag_at_the_recorded_pace() {
    assert_isolated();
    let dir = scratch("republish");
    let (_, bag) = offline(&dir, "6");
    let cfg = root().join(CONFIG);
    let base = ["runs:=1", "trials:=6"].map(String::from);
    let with = |extra: String| base.iter().cloned().chain([extra]).collect::<Vec<_>>();
    let domain = 99;
    let again = dir.join("again");
    let mut nodes = Killer(vec![
        node(env!("CARGO_BIN_EXE_recorder_node"), domain, &cfg, &with(format!("out:={}", again.display())), LOG, false),
        replay(domain, &bag, &["--speed", "2", "--readers", "1"]),
    ]);
    let said = finish(&mut nodes.0[1], Duration::from_secs(60));
    finish(&mut nodes.0[0], Duration::from_secs(60));
    let (a, b) = (read(&bag), read(&again));
    assert!(b["rosbags"].get("error").is_none(), "{}", b["rosbags"]);
    assert_eq!(a["rosbags"], b["rosbags"], "the re-recorded bag holds other messages");
    let total: u64 = a["rosbags"]["counts"].as_object().unwrap().values().map(|n| n.as_u64().unwrap()).sum();
    assert_eq!(said.trim(), format!("published {total} messages (0 skipped)"));
    assert_eq!(analyze_bag(&again, &dir.join("a2")), analyze_bag(&bag, &dir.join("a1")));
    // The simulated clock spaces steps 10 ms apart; at speed 2 the replay takes half as long
    // (never less; scheduling can only add delay).
    let (original, replayed) = (duration_ns(&bag) as f64, duration_ns(&again) as f64);
    assert!(
        replayed >= 0.45 * original && replayed <= 0.5 * original + 1e9,
        "recorded {original} ns, replayed {replayed} ns at speed 2"
    );

    // Only some topics.
    let domain = 100;
    let some = dir.join("some");
    let mut nodes = Killer(vec![
        node(env!("CARGO_BIN_EXE_recorder_node"), domain, &cfg, &with(format!("out:={}", some.display())), LOG, false),
        replay(domain, &bag, &["--speed", "max", "--topics", "/world/state,/world/outcome", "--readers", "1"]),
    ]);
    finish(&mut nodes.0[1], Duration::from_secs(60));
    finish(&mut nodes.0[0], Duration::from_secs(60));
    let c = read(&some)["rosbags"]["counts"].clone();
    let keys: Vec<&String> = c.as_object().unwrap().keys().collect();
    assert_eq!(keys, ["/world/outcome", "/world/state"]);
    assert_eq!(c["/world/state"], a["rosbags"]["counts"]["/world/state"]);

    // A topic the bag does not have is an error naming it, before any participant opens.
    let mut bad = replay(101, &bag, &["--topics", "/no/such"]);
    let status = wait_for(&mut bad, Duration::from_secs(30));
    assert_eq!(status.code(), Some(2));
}

#[test]
fn a_replay_at_full_speed_loses_nothing_to_matched_readers_twenty_times_in_a_row() {
    assert_isolated();
    let dir = scratch("max20");
    let (_, bag) = offline(&dir, "3");
    let cfg = root().join(CONFIG);
    let base = ["runs:=1", "trials:=3"].map(String::from);
    let expected = read(&bag)["rosbags"]["counts"].clone();
    for round in 0..20u16 {
        let again = dir.join(format!("again_{round}"));
        let domain = 120 + round;
        let rec = base.iter().cloned().chain([format!("out:={}", again.display())]).collect::<Vec<_>>();
        let mut nodes = Killer(vec![
            node(env!("CARGO_BIN_EXE_recorder_node"), domain, &cfg, &rec, LOG, false),
            replay(domain, &bag, &["--speed", "max", "--readers", "1"]),
        ]);
        finish(&mut nodes.0[1], Duration::from_secs(60));
        finish(&mut nodes.0[0], Duration::from_secs(60));
        assert_eq!(read(&again)["rosbags"]["counts"], expected, "round {round} lost messages");
    }
}

#[test]
fn another_tools_bag_is_republished_without_the_experiment_and_unknown_types_pass_through_with_their_recorded_qos() {
    use interactive_inference::interface::type_hash::rihs01_of;
    assert_isolated();
    let dir = scratch("foreign");
    std::fs::create_dir_all(&dir).unwrap();
    let bag = dir.join("foreign.mcap");
    let made = Command::new(python()).arg(root().join("tests/peers/foreign_bag.py")).arg(&bag).arg("5").status();
    assert!(made.unwrap().success());
    let domain = 172;
    let mut all = Killer(vec![peer(domain, &["listen", "--trials", "5", "--timeout", "30"])]);
    all.0.push(replay(domain, &bag, &["--speed", "max", "--readers", "1"]));
    finish(&mut all.0[1], Duration::from_secs(60));
    let said = finish(&mut all.0[0], Duration::from_secs(30));
    let v: serde_json::Value = serde_json::from_str(said.trim()).expect("listener JSON");
    let chatter: Vec<String> = (0..5).map(|i| format!("hello {i}")).collect();
    assert_eq!(v["got"]["chatter"], serde_json::json!(chatter), "{v}");
    let odd: Vec<serde_json::Value> =
        (0..5).map(|i| serde_json::json!([i, f64::from(i) / 4.0, format!("odd {i}")])).collect();
    assert_eq!(v["got"]["odd"], serde_json::json!(odd), "{v}");
    // Each type's hash from its recorded schema (std_msgs/String as ROS 2 publishes it).
    assert_eq!(
        v["user_data"]["rt/chatter"],
        "typehash=RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18;"
    );
    let odd_hash = rihs01_of("my_pkg/msg/Odd", "int32 a\nfloat64 b\nstring c\n").unwrap();
    assert_eq!(v["user_data"]["rt/odd"], format!("typehash={odd_hash};").as_str());
    // Each offered as its recorded publishers offered it (Jazzy's names for /chatter, Humble's
    // numbers for /odd): the latched /odd transient-local, so the listener's transient-local
    // reader is served at all (a volatile writer does not match it); /chatter volatile, though
    // its type is that of the latched parameters topic, which a bag without QoS gets.
    assert_eq!(v["durability"]["rt/chatter"], "Policy.Durability.Volatile", "{v}");
    assert_eq!(v["durability"]["rt/odd"], "Policy.Durability.TransientLocal", "{v}");
}
