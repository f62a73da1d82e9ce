//! Stand-in ROS 2 peers on the Cyclone DDS Python binding (as rclpy uses underneath) against the
//! Rust nodes: an observer decodes every topic; a peer takes the white seat and walks a fixed
//! path while the grey active-inference agent follows; a hostile peer floods the action topic
//! with garbage that the world rejects. Inside the loopback-only namespace only.

mod common;

use common::dds::{assert_isolated as start_isolated_check, finish, offline_trials, p, peer, root, Killer};
use std::process::Child;
use std::time::Duration;

fn rust_node(bin: &str, domain: u16, params: &[String]) -> Child {
    rust_node_logging(bin, domain, params, "warn,rustdds=error,ros2_client=off")
}

fn rust_node_logging(bin: &str, domain: u16, params: &[String], filter: &str) -> Child {
    common::dds::node(bin, domain, &root().join("config/sim2_leader_red.yaml"), params, filter, false)
}

/// Both active-inference agents with the shared parameters `common`.
fn spawn_agents(all: &mut Killer, domain: u16, common: &[String]) {
    for seat in ["white", "grey"] {
        let mut params = common.to_vec();
        params.push(format!("seat:={seat}"));
        all.0.push(rust_node(env!("CARGO_BIN_EXE_agent_node"), domain, &params));
    }
}

#[test]
fn an_observer_decodes_every_topic() {
    start_isolated_check();
    let domain = 71;
    let out = std::env::temp_dir().join(format!("ii-peers-obs-{}", std::process::id()));
    let mut all = Killer(vec![peer(domain, &["observe", "--trials", "6", "--timeout", "60"])]);
    let common = [p("runs:=1"), p("trials:=6"), p("observers:=1")];
    spawn_agents(&mut all, domain, &common);
    let mut world = common.to_vec();
    world.push(format!("out:={}", out.display()));
    all.0.push(rust_node_logging(
        env!("CARGO_BIN_EXE_world_node"),
        domain,
        &world,
        "info,rustdds=error,ros2_client=off",
    ));
    let summary = finish(&mut all.0[0], Duration::from_secs(90));
    for c in all.0.iter_mut().skip(1) {
        finish(c, Duration::from_secs(30));
    }
    let v: serde_json::Value = serde_json::from_str(summary.trim()).expect("observer JSON");
    let csv = std::fs::read_to_string(out.join("trials.csv")).unwrap();
    let steps: u64 = csv.lines().skip(1).filter_map(|l| l.split(',').nth(3)?.parse::<u64>().ok()).sum();
    let c = &v["counts"];
    assert_eq!(c["maze/layout"], 1, "{v}");
    assert_eq!(c["world/state"], steps, "{v}");
    assert_eq!(c["world/outcome"], 6, "{v}");
    assert_eq!(c["agents/action"], 2 * steps, "{v}");
    assert_eq!(c["agents/white/diagnostics"], steps, "{v}");
    assert_eq!(c["agents/grey/diagnostics"], steps, "{v}");
    assert_eq!(c["agents/white/pose"], steps, "{v}");
    assert_eq!(c["agents/grey/pose"], steps, "{v}");
    assert_eq!(c["maze/markers"], 1, "{v}");
    assert_eq!(c["world/parameters"], 1, "{v}");
    assert_eq!(v["parameters"]["seed"], 100, "the run's parameters are published: {v}");
    assert_eq!(v["parameters"]["config"]["experiment"], "sim2_leader_red");
    assert_eq!(v["markers"], 24, "walls, two buttons and 21 cell labels: {v}");
    assert_eq!(v["layout"]["red"], 10);
    assert_eq!(v["beliefs_ok"], true);
    // The nodes' log records reach /rosout (as well as the terminal).
    let rosout = v["rosout"].as_array().expect("rosout records");
    assert!(
        rosout.iter().any(|r| r["name"] == "maze_world" && r["msg"].as_str().unwrap_or("").contains("step_round_trip_median_us")),
        "no /rosout record from the world: {rosout:?}"
    );
    let world_outcomes: Vec<String> =
        csv.lines().skip(1).map(|l| l.split(',').nth(2).unwrap_or("").to_string()).collect();
    let seen: Vec<String> =
        v["outcomes"].as_array().unwrap().iter().map(|o| o["outcome"].as_str().unwrap_or("").to_string()).collect();
    assert_eq!(seen, world_outcomes);
}

#[test]
fn a_stand_in_peer_takes_the_white_seat_and_the_grey_agent_follows_it_to_red() {
    start_isolated_check();
    common::dds::peer_takes_the_white_seat(common::dds::PeerKind::PythonCyclone, 72, Duration::ZERO);
}

#[test]
fn garbage_on_the_action_topic_is_rejected_and_the_run_is_unchanged() {
    start_isolated_check();
    let domain = 73;
    let out = std::env::temp_dir().join(format!("ii-peers-garbage-{}", std::process::id()));
    // The flood must overlap the run: the peer starts first and the world is paced (~2 s).
    let mut all = Killer(vec![peer(domain, &["garbage", "--seat", "white", "--timeout", "8"])]);
    std::thread::sleep(Duration::from_millis(1000));
    let common = [p("runs:=2"), p("trials:=6")];
    spawn_agents(&mut all, domain, &common);
    let mut world = common.to_vec();
    world.push(format!("out:={}", out.display()));
    world.push(p("step_timeout:=5.0"));
    world.push(p("step_period:=0.02"));
    all.0.push(rust_node(env!("CARGO_BIN_EXE_world_node"), domain, &world));
    for c in all.0.iter_mut().skip(1) {
        finish(c, Duration::from_secs(60));
    }
    finish(&mut all.0[0], Duration::from_secs(30));
    let timing = std::fs::read_to_string(out.join("timing.txt")).unwrap();
    let rejected: u64 = timing.lines().find_map(|l| l.strip_prefix("rejected_actions ")?.parse().ok()).unwrap();
    assert!(rejected > 0, "no garbage reached the world: {timing}");
    let offline = offline_trials(&root().join("config/sim2_leader_red.yaml"), "2", "6", &out.join("offline"));
    assert_eq!(std::fs::read_to_string(out.join("trials.csv")).unwrap(), offline, "garbage changed the run");
    eprintln!("rejected {rejected} garbage actions");
}

#[test]
fn world_states_that_are_not_the_worlds_leave_the_run_unchanged() {
    start_isolated_check();
    let domain = 76;
    let out = std::env::temp_dir().join(format!("ii-peers-forge-{}", std::process::id()));
    // The forger starts first; during the first trial it sees (the world is paced) it publishes
    // states for the next two trials: malformed ones and well-formed trial starts. The seats
    // follow the world they heard first and refuse the rest (decision 0024).
    let mut all = Killer(vec![peer(domain, &["forge", "--timeout", "60"])]);
    std::thread::sleep(Duration::from_millis(1000));
    let common = [p("runs:=1"), p("trials:=6")];
    spawn_agents(&mut all, domain, &common);
    let mut world = common.to_vec();
    world.extend([format!("out:={}", out.display()), p("step_period:=0.03")]);
    all.0.push(rust_node(env!("CARGO_BIN_EXE_world_node"), domain, &world));
    let said = finish(&mut all.0[0], Duration::from_secs(60));
    let v: serde_json::Value = serde_json::from_str(said.trim()).expect("forger JSON");
    assert_eq!(v["sent"], 6, "the forger saw no world state: {v}");
    let seen_trial = v["seen"][1].as_u64().unwrap_or(99);
    assert!(seen_trial <= 4, "the forgeries were meant to land before the last trials: {v}");
    for c in all.0.iter_mut().skip(1) {
        finish(c, Duration::from_secs(60));
    }
    let offline = offline_trials(&root().join("config/sim2_leader_red.yaml"), "1", "6", &out.join("offline"));
    let outcomes = std::fs::read_to_string(out.join("outcomes.csv")).unwrap();
    assert!(!outcomes.contains("timeout"), "an agent skipped a trial:\n{outcomes}");
    assert_eq!(std::fs::read_to_string(out.join("trials.csv")).unwrap(), offline, "the forged states changed the run");
}

#[test]
fn every_endpoint_announces_its_type_hash_in_user_data_as_rmw_does() {
    use interactive_inference::interface::type_hash::rihs01_of;
    use interactive_inference::interface::Topic;
    use interactive_inference::maze::Seat;
    start_isolated_check();
    let domain = 171;
    let out = std::env::temp_dir().join(format!("ii-peers-hash-{}", std::process::id()));
    let mut all = Killer(vec![peer(domain, &["endpoints", "--timeout", "8"])]);
    let common = [p("runs:=1"), p("trials:=2")];
    spawn_agents(&mut all, domain, &common);
    let mut world = common.to_vec();
    world.extend([format!("out:={}", out.display()), p("step_period:=0.2")]);
    all.0.push(rust_node(env!("CARGO_BIN_EXE_world_node"), domain, &world));
    let said = finish(&mut all.0[0], Duration::from_secs(30));
    for c in all.0.iter_mut().skip(1) {
        finish(c, Duration::from_secs(30));
    }
    let v: serde_json::Value = serde_json::from_str(said.trim()).expect("peer JSON");
    let endpoints = v["endpoints"].as_array().expect("endpoints");
    for topic in Topic::all(&Seat::BOTH) {
        let expected = format!("typehash={};", rihs01_of(&topic.ros_type(), &topic.schema()).unwrap());
        let on_topic: Vec<_> = endpoints.iter().filter(|e| e["topic"] == format!("rt/{}", topic.name())).collect();
        assert!(on_topic.iter().any(|e| e["kind"] == "writer"), "no writer of {} seen: {v}", topic.name());
        for e in on_topic {
            assert_eq!(e["user_data"], expected.as_str(), "{e}");
        }
    }
    // Readers too: the agents read the states, the world reads the actions.
    for (topic, readers) in [("rt/world/state", 2), ("rt/agents/action", 1)] {
        let seen = endpoints.iter().filter(|e| e["topic"] == topic && e["kind"] == "reader").count();
        assert!(seen >= readers, "{seen} readers of {topic}: {v}");
    }
    // std_msgs/String, as ROS 2 publishes its hash.
    let parameters = endpoints.iter().find(|e| e["topic"] == "rt/world/parameters").unwrap();
    assert_eq!(
        parameters["user_data"],
        "typehash=RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18;"
    );
}

/// Stops `child` for `pause` (SIGSTOP, then SIGCONT).
fn pause(child: &Child, pause: Duration) {
    let pid = child.id().to_string();
    assert!(std::process::Command::new("kill").args(["-STOP", &pid]).status().unwrap().success());
    std::thread::sleep(pause);
    assert!(std::process::Command::new("kill").args(["-CONT", &pid]).status().unwrap().success());
}

#[test]
fn a_seat_has_one_owner_and_an_impostor_is_rejected() {
    start_isolated_check();
    let domain = 77;
    let out = std::env::temp_dir().join(format!("ii-peers-impostor-{}", std::process::id()));
    // From trial 2 on, the impostor answers every state for white with a wait, from its own
    // writer. The white agent took the seat at trial 1; while it is paused for 0.3 s the
    // impostor's answers come first, and the world refuses them because the seat is held.
    let mut all = Killer(vec![peer(domain, &["impostor", "--seat", "white", "--from-trial", "2", "--timeout", "12"])]);
    std::thread::sleep(Duration::from_millis(1000));
    let common = [p("runs:=1"), p("trials:=12")];
    spawn_agents(&mut all, domain, &common);
    let mut world = common.to_vec();
    world.extend([format!("out:={}", out.display()), p("step_period:=0.03"), p("step_timeout:=5.0")]);
    all.0.push(rust_node(env!("CARGO_BIN_EXE_world_node"), domain, &world));
    std::thread::sleep(Duration::from_millis(2500));
    pause(&all.0[1], Duration::from_millis(300));
    for c in all.0.iter_mut().skip(1) {
        finish(c, Duration::from_secs(60));
    }
    finish(&mut all.0[0], Duration::from_secs(30));
    let timing = std::fs::read_to_string(out.join("timing.txt")).unwrap();
    let not_owner: u64 = timing.lines().find_map(|l| l.strip_prefix("rejected_not_owner ")?.parse().ok()).unwrap();
    assert!(not_owner > 0, "the impostor never came first: {timing}");
    let offline = offline_trials(&root().join("config/sim2_leader_red.yaml"), "1", "12", &out.join("offline"));
    assert_eq!(std::fs::read_to_string(out.join("trials.csv")).unwrap(), offline, "the impostor changed the run");
}

fn seat_run(domain: u16, path: &str, partner: &str, tag: &str) -> Vec<Vec<String>> {
    let out = std::env::temp_dir().join(format!("ii-peers-{tag}-{}", std::process::id()));
    let mut all =
        Killer(vec![peer(domain, &["seat", "--seat", "white", "--path", path, "--trials", "10", "--timeout", "60"])]);
    all.0.push(rust_node(
        env!("CARGO_BIN_EXE_agent_node"),
        domain,
        &[p("runs:=1"), p("trials:=10"), p("seat:=grey"), format!("partner:={partner}")],
    ));
    all.0.push(rust_node(
        env!("CARGO_BIN_EXE_world_node"),
        domain,
        &[p("runs:=1"), p("trials:=10"), format!("out:={}", out.display())],
    ));
    finish(&mut all.0[0], Duration::from_secs(90));
    for c in all.0.iter_mut().skip(1) {
        finish(c, Duration::from_secs(30));
    }
    let csv = std::fs::read_to_string(out.join("trials.csv")).unwrap();
    csv.lines().skip(1).map(|l| l.split(',').map(str::to_string).collect()).collect()
}

#[test]
fn with_a_partner_outside_its_plans_the_receding_horizon_agent_does_not_freeze() {
    start_isolated_check();
    // White waits twice, then takes the perimeter to red: a move sequence no plan contains.
    let reference = seat_run(74, "WWUULLD", "model", "freeze");
    let receding = seat_run(75, "WWUULLD", "external", "receding");
    let grey_path = |row: &Vec<String>| row[5].clone();
    let stuck = |row: &Vec<String>| grey_path(row).split('-').skip(2).all(|c| c == "7");
    assert!(reference.iter().all(stuck), "the reference filter was expected to freeze: {reference:?}");
    assert!(receding.iter().all(|r| !stuck(r)), "the receding-horizon agent froze: {receding:?}");
    let red = receding.iter().filter(|r| r[2] == "red").count();
    assert!(red >= 2, "receding horizon reached red in only {red} of 10 trials: {receding:?}");
    eprintln!("receding horizon: {red} of 10 trials on red (reference filter: 0)");
}
