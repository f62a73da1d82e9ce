//! `simulate --bag`: a rosbag2 bag (MCAP + metadata.yaml v8) that two independent readers
//! (rosbags; mcap + mcap-ros2-support with the stored ros2msg schemas) decode to exactly what
//! the run produced, and whose metadata has every field rosbag2 requires.

mod common;

use common::dds::{python, root};
use interactive_inference::interface::type_hash::rihs01_of;
use interactive_inference::maze::Seat;
use std::process::Command;

fn simulate_with_bag(out: &std::path::Path) {
    simulate_with_bag_as(out, &[]);
}

/// `simulate --bag` with `extra` arguments (`--ros-distro`, `--bag-compression`).
fn simulate_with_bag_as(out: &std::path::Path, extra: &[&str]) {
    let status = Command::new(env!("CARGO_BIN_EXE_interactive_inference"))
        .env("RUST_LOG", "warn")
        .args(["simulate", "--runs", "3", "--trials", "5", "--steps", "--config"])
        .arg(root().join("config/sim2_leader_red.yaml"))
        .arg("--out")
        .arg(out)
        .arg("--bag")
        .arg(out.join("bag"))
        .args(extra)
        .status()
        .unwrap();
    assert!(status.success());
}

/// lz4-compressed chunks (`--bag-compression lz4`): rosbags and the Python mcap reader in time
/// order decode them as the plain bag, and `analyze` gives the run's trials.
#[test]
fn a_bag_with_lz4_chunks_reads_like_the_plain_one() {
    let out = std::env::temp_dir().join(format!("ii-bag-lz4-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    simulate_with_bag_as(&out, &["--bag-compression", "lz4"]);
    let bag = out.join("bag");
    let mcap = std::fs::read(bag.join("bag_0.mcap")).unwrap();
    let summary = mcap::Summary::read(&mcap).unwrap().unwrap();
    assert!(!summary.chunk_indexes.is_empty() && summary.chunk_indexes.iter().all(|c| c.compression == "lz4"));
    let read =
        Command::new(python()).arg(root().join("tests/peers/read_bag.py")).arg(&bag).arg(root().join("msg")).output();
    let read = read.unwrap();
    assert!(read.status.success(), "{}", String::from_utf8_lossy(&read.stderr));
    let v: serde_json::Value = serde_json::from_slice(&read.stdout).expect("reader JSON");
    assert!(v["rosbags"].get("error").is_none(), "rosbags: {}", v["rosbags"]);
    assert_eq!(v["rosbags"], v["mcap"]);
    assert_eq!(v["mcap_time_order"]["counts"], v["rosbags"]["counts"]);
    let analyzed = Command::new(env!("CARGO_BIN_EXE_interactive_inference"))
        .args(["analyze"])
        .arg(&bag)
        .arg("--out")
        .arg(out.join("analyzed"))
        .status()
        .unwrap();
    assert!(analyzed.success());
    let trials = |p: std::path::PathBuf| std::fs::read_to_string(p).unwrap();
    assert_eq!(trials(out.join("analyzed/trials.csv")), trials(out.join("trials.csv")));
    let _ = std::fs::remove_dir_all(&out);
}

/// A bag for Humble's rosbag2, zstd-compressed: metadata version 5 with the QoS as YAML text
/// of rmw's enum numbers (what Humble's `ros2 bag` parses; Jazzy's reads it too), no type
/// hashes; rosbags and the Python mcap reader in time order decode it as the Jazzy bag.
#[test]
fn a_humble_bag_with_zstd_chunks_reads_like_the_jazzy_one() {
    let out = std::env::temp_dir().join(format!("ii-bag-humble-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    simulate_with_bag_as(&out, &["--ros-distro", "humble", "--bag-compression", "zstd"]);
    let bag = out.join("bag");
    let meta: serde_yaml::Value =
        serde_yaml::from_str(&std::fs::read_to_string(bag.join("metadata.yaml")).unwrap()).unwrap();
    let info = &meta["rosbag2_bagfile_information"];
    assert_eq!(info["version"].as_u64(), Some(5));
    for t in info["topics_with_message_count"].as_sequence().unwrap() {
        let topic = &t["topic_metadata"];
        assert!(topic.get("type_description_hash").is_none(), "Humble has no type hashes: {topic:?}");
        let text = topic["offered_qos_profiles"].as_str().expect("Humble keeps the QoS as text");
        let profiles: serde_yaml::Value = serde_yaml::from_str(text).unwrap();
        let latched = ["/maze/layout", "/maze/markers", "/world/parameters"].contains(&topic["name"].as_str().unwrap());
        assert_eq!(profiles[0]["durability"].as_u64(), Some(if latched { 1 } else { 2 }), "{text}");
        assert_eq!((profiles[0]["history"].as_u64(), profiles[0]["reliability"].as_u64()), (Some(1), Some(1)));
    }
    let read = Command::new(python())
        .arg(root().join("tests/peers/read_bag.py"))
        .arg(&bag)
        .arg(root().join("msg"))
        .output()
        .unwrap();
    assert!(read.status.success(), "{}", String::from_utf8_lossy(&read.stderr));
    let v: serde_json::Value = serde_json::from_slice(&read.stdout).expect("reader JSON");
    assert!(v["rosbags"].get("error").is_none(), "rosbags: {}", v["rosbags"]);
    assert_eq!(v["rosbags"], v["mcap"]);
    let t = &v["mcap_time_order"];
    assert_eq!(t["counts"], v["rosbags"]["counts"], "{t}");
    assert!(t["chunks"].as_u64() > Some(0));
    let mcap = std::fs::read(bag.join("bag_0.mcap")).unwrap();
    let summary = mcap::Summary::read(&mcap).unwrap().unwrap();
    assert!(summary.chunk_indexes.iter().all(|c| c.compression == "zstd"), "zstd chunks");
    let channels: Vec<_> = summary.channels.values().collect();
    assert!(channels.iter().all(|c| !c.metadata.contains_key("topic_type_hash")), "no type hash for Humble");
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn both_readers_decode_the_offline_bag_to_what_the_run_produced() {
    let out = std::env::temp_dir().join(format!("ii-bag-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    simulate_with_bag(&out);
    let read = Command::new(python())
        .arg(root().join("tests/peers/read_bag.py"))
        .arg(out.join("bag"))
        .arg(root().join("msg"))
        .output()
        .unwrap();
    assert!(read.status.success(), "{}", String::from_utf8_lossy(&read.stderr));
    let v: serde_json::Value = serde_json::from_slice(&read.stdout).expect("reader JSON");
    assert_eq!(v["rosbags"], v["mcap"], "the two readers disagree");
    let r = &v["rosbags"];
    // In log-time order through the summary's chunk indexes (as a player reads), the same.
    let t = &v["mcap_time_order"];
    assert!(t.get("error").is_none(), "time-ordered reading failed: {t}");
    for key in ["counts", "states", "outcomes", "layout", "markers", "parameters"] {
        assert_eq!(t[key], r[key], "time-ordered reading differs in {key}");
    }
    assert!(t["chunks"].as_u64() > Some(0) && t["chunks"] == t["chunk_indexes"], "chunked and indexed: {t}");
    let channels = r["counts"].as_object().unwrap().len();
    assert_eq!(t["indexed_channels"].as_array().unwrap().len(), channels, "every channel has message indexes");
    // The rosbag2 record: what metadata.yaml says, as rosbag2 stores it in the file.
    let serialized = t["metadata"]["rosbag2"]["serialized_metadata"].as_str().expect("rosbag2 metadata record");
    let yaml = std::fs::read_to_string(out.join("bag/metadata.yaml")).unwrap();
    let inner: serde_yaml::Value =
        serde_yaml::from_str::<serde_yaml::Value>(&yaml).unwrap()["rosbag2_bagfile_information"].clone();
    assert_eq!(serde_yaml::from_str::<serde_yaml::Value>(serialized).unwrap(), inner);
    let trials = std::fs::read_to_string(out.join("trials.csv")).unwrap();
    let rows: Vec<Vec<&str>> = trials.lines().skip(1).map(|l| l.split(',').collect()).collect();
    let steps: u64 = rows.iter().map(|c| c[3].parse::<u64>().unwrap()).sum();
    let c = &r["counts"];
    assert_eq!(c["/maze/layout"], 1);
    assert_eq!(c["/world/state"], steps);
    assert_eq!(c["/agents/action"], 2 * steps);
    assert_eq!(c["/agents/white/diagnostics"], steps);
    assert_eq!(c["/agents/grey/diagnostics"], steps);
    assert_eq!(c["/world/outcome"], rows.len() as u64);
    assert_eq!((c["/maze/markers"].as_u64(), c["/world/parameters"].as_u64()), (Some(1), Some(1)));
    assert_eq!(r["parameters"], serde_json::json!({"seed": 100, "runs": 3, "experiment": "sim2_leader_red"}));
    let markers = r["markers"].as_array().unwrap();
    assert!(markers.iter().any(|m| m[0] == "walls" && m[4].as_u64() > Some(0)), "no wall cubes: {markers:?}");
    // Every pose is the state's cell, placed as the world places it.
    let maze =
        interactive_inference::config::load(&root().join("config/sim2_leader_red.yaml")).unwrap().experiment.maze;
    for (i, seat) in ["white", "grey"].iter().enumerate() {
        let poses: Vec<&serde_json::Value> = r["poses"].as_array().unwrap().iter().filter(|p| p[0] == *seat).collect();
        let states = r["states"].as_array().unwrap();
        assert_eq!(poses.len(), states.len());
        for (pose, state) in poses.iter().zip(states) {
            let cell = maze.grid.cell(state[3][i].as_u64().unwrap() as usize).unwrap();
            let (row, col) = maze.grid.coords(cell);
            assert_eq!((pose[1].as_f64(), pose[2].as_f64()), (Some(col as f64), Some(-(row as f64))));
        }
    }
    for (o, row) in r["outcomes"].as_array().unwrap().iter().zip(&rows) {
        assert_eq!(o[0].to_string(), row[0]);
        assert_eq!(o[1].to_string(), row[1]);
        assert_eq!(o[2], row[2]);
        assert_eq!(o[3].to_string(), row[3]);
    }
    assert_eq!(r["layout"]["experiment"], "sim2_leader_red");
    // Every first-step diagnostic equals the run's steps.jsonl record, value for value.
    let jsonl = std::fs::read_to_string(out.join("steps.jsonl")).unwrap();
    let firsts: Vec<serde_json::Value> =
        jsonl.lines().map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap()).filter(|s| s["t"] == 1).collect();
    let diags = r["first_steps"].as_array().unwrap();
    assert_eq!(diags.len(), firsts.len());
    for d in diags {
        let s = firsts
            .iter()
            .find(|s| s["agent"] == d[0] && s["run"] == d[1] && s["trial"] == d[2])
            .expect("matching step");
        assert_eq!(d[5], s["belief_context"]);
        assert_eq!(d[6], s["allowed"]);
        assert_eq!(d[7], s["g"]);
        assert_eq!(d[8], s["precision"]);
    }
}

#[test]
fn metadata_has_every_field_rosbag2_requires() {
    let out = std::env::temp_dir().join(format!("ii-bag-meta-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    simulate_with_bag(&out);
    let bag = out.join("bag");
    let meta: serde_yaml::Value =
        serde_yaml::from_str(&std::fs::read_to_string(bag.join("metadata.yaml")).unwrap()).unwrap();
    let info = &meta["rosbag2_bagfile_information"];
    let get = |path: &[&str]| -> serde_yaml::Value {
        let mut v = info.clone();
        for k in path {
            v = v.get(*k).cloned().unwrap_or_else(|| panic!("metadata.yaml lacks {}", path.join(".")));
        }
        v
    };
    assert_eq!(get(&["version"]).as_u64(), Some(9));
    assert_eq!(get(&["storage_identifier"]).as_str(), Some("mcap"));
    let total = get(&["message_count"]).as_u64().unwrap();
    get(&["duration", "nanoseconds"]).as_u64().unwrap();
    // A real start time (when simulate ran), never 1970.
    let start = get(&["starting_time", "nanoseconds_since_epoch"]).as_u64().unwrap();
    let now = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap().as_nanos() as u64;
    assert!(start <= now && now - start < 3_600_000_000_000, "starting_time {start} is not when the bag was written");
    assert!(get(&["compression_format"]).is_string() && get(&["compression_mode"]).is_string());
    assert!(get(&["ros_distro"]).is_string());
    for f in get(&["relative_file_paths"]).as_sequence().unwrap() {
        assert!(bag.join(f.as_str().unwrap()).exists(), "listed file missing");
    }
    let mut sum = 0;
    for t in get(&["topics_with_message_count"]).as_sequence().unwrap() {
        let m = &t["topic_metadata"];
        for k in ["name", "type", "serialization_format", "type_description_hash"] {
            assert!(m.get(k).is_some_and(|v| v.is_string()), "topic_metadata.{k} missing or not a string");
        }
        // Version 9 (Jazzy): the offered QoS as a list; latched topics transient-local.
        let qos = m["offered_qos_profiles"].as_sequence().expect("offered_qos_profiles is a list");
        let latched = ["/maze/layout", "/maze/markers", "/world/parameters"].contains(&m["name"].as_str().unwrap());
        assert_eq!(qos[0]["durability"].as_str(), Some(if latched { "transient_local" } else { "volatile" }), "{m:?}");
        assert_eq!((qos[0]["reliability"].as_str(), qos[0]["depth"].as_u64()), (Some("reliable"), Some(10)));
        assert_eq!(m["serialization_format"].as_str(), Some("cdr"));
        // The type's RIHS01 hash (checked against rosbags' in tests/interface.rs).
        let topic = interactive_inference::interface::Topic::from_recorded(m["name"].as_str().unwrap(), &Seat::BOTH)
            .expect("a registry topic");
        let hash = rihs01_of(&topic.ros_type(), &topic.schema()).unwrap();
        assert_eq!(m["type_description_hash"].as_str(), Some(hash.as_str()), "{m:?}");
        sum += t["message_count"].as_u64().unwrap();
    }
    assert_eq!(sum, total);
    // Each MCAP channel carries the same QoS as rosbag2's `offered_qos_profiles` metadata.
    let bytes = std::fs::read(bag.join("bag_0.mcap")).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().expect("a summary");
    assert!(!summary.channels.is_empty());
    for ch in summary.channels.values() {
        let qos = ch.metadata.get("offered_qos_profiles").unwrap_or_else(|| panic!("{}: no QoS", ch.topic));
        let latched = ["/maze/layout", "/maze/markers", "/world/parameters"].contains(&ch.topic.as_str());
        assert!(qos.contains(if latched { "durability: transient_local" } else { "durability: volatile" }), "{qos}");
        let hash = ch.metadata.get("topic_type_hash").unwrap_or_else(|| panic!("{}: no type hash", ch.topic));
        let schema = ch.schema.as_ref().expect("a schema");
        assert_eq!(hash, &rihs01_of(&schema.name, &String::from_utf8_lossy(&schema.data)).unwrap(), "{}", ch.topic);
    }
    for f in get(&["files"]).as_sequence().unwrap() {
        assert!(f["path"].is_string() && f["message_count"].as_u64() == Some(total));
        f["starting_time"]["nanoseconds_since_epoch"].as_u64().unwrap();
        f["duration"]["nanoseconds"].as_u64().unwrap();
    }
    let custom = get(&["custom_data"]);
    assert_eq!(custom["seed"].as_str(), Some("100"));
    assert!(custom["config"].as_str().unwrap().contains("sim2_leader_red"));
    assert_eq!(custom["crate_version"].as_str(), Some(env!("CARGO_PKG_VERSION")));
    // A directory that already holds a bag is refused, not overwritten.
    let again = Command::new(env!("CARGO_BIN_EXE_interactive_inference"))
        .env("RUST_LOG", "warn")
        .args(["simulate", "--runs", "1", "--trials", "1", "--config"])
        .arg(root().join("config/sim2_leader_red.yaml"))
        .arg("--out")
        .arg(out.join("again"))
        .arg("--bag")
        .arg(&bag)
        .output()
        .unwrap();
    assert_eq!(again.status.code(), Some(2));
    // --bag-start fixes the clock (to compare bags byte for byte); a bad one is refused.
    let fixed = out.join("fixed");
    let run = |start: &str, dir: &std::path::Path| {
        Command::new(env!("CARGO_BIN_EXE_interactive_inference"))
            .env("RUST_LOG", "warn")
            .args(["simulate", "--runs", "1", "--trials", "1", "--bag-start", start, "--config"])
            .arg(root().join("config/sim2_leader_red.yaml"))
            .arg("--out")
            .arg(dir)
            .arg("--bag")
            .arg(dir.join("bag"))
            .output()
            .unwrap()
    };
    assert!(run("1767225600", &fixed).status.success());
    let meta: serde_yaml::Value =
        serde_yaml::from_str(&std::fs::read_to_string(fixed.join("bag/metadata.yaml")).unwrap()).unwrap();
    let fixed_start = &meta["rosbag2_bagfile_information"]["starting_time"]["nanoseconds_since_epoch"];
    assert_eq!(fixed_start.as_u64(), Some(1_767_225_600_000_000_000));
    let bad = run("99999999999", &out.join("bad"));
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--bag-start"), "{}", String::from_utf8_lossy(&bad.stderr));
    let said = String::from_utf8_lossy(&again.stderr);
    assert!(said.contains("--bag") && said.contains("not empty") && said.contains("--force"), "{said}");
    assert!(bag.join("metadata.yaml").exists(), "the bag is untouched");
}

#[test]
fn analyze_of_a_simulated_bag_equals_summarize_of_the_same_run() {
    let out = std::env::temp_dir().join(format!("ii-bag-analyze-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    simulate_with_bag(&out);
    let bin = env!("CARGO_BIN_EXE_interactive_inference");
    assert!(Command::new(bin).env("RUST_LOG", "warn").arg("summarize").arg(&out).output().unwrap().status.success());
    let analyzed = out.join("analysis");
    let a = Command::new(bin)
        .env("RUST_LOG", "warn")
        .arg("analyze")
        .arg(out.join("bag"))
        .arg("--out")
        .arg(&analyzed)
        .output()
        .unwrap();
    assert!(a.status.success(), "{}", String::from_utf8_lossy(&a.stderr));
    for f in ["trials.csv", "summary.csv"] {
        assert_eq!(
            std::fs::read_to_string(analyzed.join(f)).unwrap(),
            std::fs::read_to_string(out.join(f)).unwrap(),
            "{f} of the bag differs from the run's"
        );
    }
    let bad = Command::new(bin).env("RUST_LOG", "warn").arg("analyze").arg(out.join("nothing")).output().unwrap();
    assert_eq!(bad.status.code(), Some(2));
    // A bare .mcap (as rosbag2 reads one, without metadata.yaml) analyzes to the same trials;
    // the experiment comes from its /world/parameters.
    let bare = out.join("bare.mcap");
    std::fs::copy(out.join("bag/bag_0.mcap"), &bare).unwrap();
    let from_bare = out.join("analysis_bare");
    let a = Command::new(bin)
        .env("RUST_LOG", "warn")
        .arg("analyze")
        .arg(&bare)
        .arg("--out")
        .arg(&from_bare)
        .output()
        .unwrap();
    assert!(a.status.success(), "{}", String::from_utf8_lossy(&a.stderr));
    assert_eq!(
        std::fs::read_to_string(from_bare.join("trials.csv")).unwrap(),
        std::fs::read_to_string(out.join("trials.csv")).unwrap()
    );
    // One without the world's parameters says why it cannot be analyzed.
    let empty = out.join("empty.mcap");
    let mut w = mcap::Writer::new(std::io::BufWriter::new(std::fs::File::create(&empty).unwrap())).unwrap();
    let ch = w.add_channel(0, "/chatter", "cdr", &Default::default()).unwrap();
    w.write_to_known_channel(
        &mcap::records::MessageHeader { channel_id: ch, sequence: 0, log_time: 1, publish_time: 1 },
        b"x",
    )
    .unwrap();
    w.finish().unwrap();
    drop(w);
    let e = Command::new(bin)
        .env("RUST_LOG", "warn")
        .arg("analyze")
        .arg(&empty)
        .arg("--out")
        .arg(out.join("e"))
        .output()
        .unwrap();
    assert_eq!(e.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&e.stderr).contains("/world/parameters"), "{}", String::from_utf8_lossy(&e.stderr));
}

#[test]
fn the_analysis_example_loads_a_bag_into_pandas_and_plots_the_beliefs() {
    let out = std::env::temp_dir().join(format!("ii-bag-pandas-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    simulate_with_bag(&out);
    let png = out.join("beliefs.png");
    let run = Command::new(python())
        .arg(root().join("launch_scripts/bag_beliefs.py"))
        .arg(out.join("bag"))
        .arg(&png)
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let table = String::from_utf8_lossy(&run.stdout);
    assert!(table.contains("prior_RR") && table.contains("white") && table.contains("grey"), "{table}");
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
}

#[test]
fn chunked_compressed_bags_without_custom_data_analyze_like_the_original() {
    // As other tools write bags: compressed chunks (Foxglove, the mcap CLI) and no custom_data
    // (`ros2 bag record`); the experiment then comes from the recorded /world/parameters.
    let out = std::env::temp_dir().join(format!("ii-bag-chunked-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    simulate_with_bag(&out);
    let original = common::dds::analyze_bag(&out.join("bag"), &out.join("a0"));
    for compression in ["zstd", "lz4"] {
        let copy = out.join(format!("bag_{compression}"));
        let status = Command::new(python())
            .arg(root().join("tests/peers/rechunk_bag.py"))
            .arg(out.join("bag"))
            .arg(&copy)
            .arg(compression)
            .status()
            .unwrap();
        assert!(status.success());
        let meta = std::fs::read_to_string(copy.join("metadata.yaml")).unwrap();
        assert!(!meta.contains("custom_data"), "the copy must lack custom_data");
        let bytes = std::fs::read(copy.join("bag_0.mcap")).unwrap();
        let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
        assert!(summary.chunk_indexes.len() > 10, "{compression}: {} chunks", summary.chunk_indexes.len());
        assert!(summary.chunk_indexes.iter().all(|c| c.compression == compression));
        assert_eq!(common::dds::analyze_bag(&copy, &out.join(format!("a_{compression}"))), original, "{compression}");
    }
    // Without custom_data and without parameters, the error says what is missing.
    let bare = out.join("bare");
    std::fs::create_dir_all(&bare).unwrap();
    let meta = std::fs::read_to_string(out.join("bag_zstd/metadata.yaml")).unwrap();
    std::fs::write(bare.join("metadata.yaml"), meta).unwrap();
    let mut w =
        mcap::Writer::new(std::io::BufWriter::new(std::fs::File::create(bare.join("bag_0.mcap")).unwrap())).unwrap();
    w.finish().unwrap();
    drop(w);
    let a = Command::new(env!("CARGO_BIN_EXE_interactive_inference")).arg("analyze").arg(&bare).output().unwrap();
    assert_eq!(a.status.code(), Some(2));
    let err = String::from_utf8_lossy(&a.stderr);
    assert!(
        err.contains("metadata.yaml") && err.contains("custom_data.config") && err.contains("/world/parameters"),
        "{err}"
    );
}

#[test]
fn repair_makes_a_cut_bag_open_in_both_readers_with_every_complete_record() {
    let out = std::env::temp_dir().join(format!("ii-bag-repair-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    simulate_with_bag(&out);
    let bag = out.join("bag");
    let repair = |dir: &std::path::Path| {
        let r = Command::new(env!("CARGO_BIN_EXE_interactive_inference")).arg("repair").arg(dir).output().unwrap();
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        String::from_utf8_lossy(&r.stdout).into_owned()
    };
    assert!(repair(&bag).contains("nothing to do"), "a complete bag is left alone");
    // Cut the file in the middle of a record: the summary, footer and a partial tail are gone.
    let file = bag.join("bag_0.mcap");
    let bytes = std::fs::read(&file).unwrap();
    std::fs::write(&file, &bytes[..bytes.len() * 3 / 5 + 7]).unwrap();
    let read = |dir: &std::path::Path| common::dds::read_bag(dir);
    let cut = read(&bag);
    assert!(cut["rosbags"].get("error").is_some(), "rosbags was expected to refuse the cut file");
    assert!(cut["mcap"].get("error").is_some(), "mcap's seeking reader was expected to refuse the cut file");
    let said = repair(&bag);
    let complete: u64 = said
        .split("rewritten with ")
        .nth(1)
        .and_then(|rest| rest.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("{said}"));
    assert!(said.contains("an incomplete last record dropped"), "{said}");
    let fixed = read(&bag);
    assert!(fixed["rosbags"].get("error").is_none(), "{}", fixed["rosbags"]);
    assert_eq!(fixed["rosbags"], fixed["mcap"]);
    // The Python stream reader gets the complete chunks before the cut; repair also keeps the
    // complete records of the chunk the cut goes through (decision 0023). Both are in order.
    let counts =
        |v: &serde_json::Value| -> u64 { v["counts"].as_object().unwrap().values().map(|n| n.as_u64().unwrap()).sum() };
    assert_eq!(counts(&fixed["mcap"]), complete);
    assert!(complete >= counts(&cut["mcap_stream"]) && complete > 0, "{said}");
    let (streamed, kept) =
        (cut["mcap_stream"]["states"].as_array().unwrap(), fixed["mcap"]["states"].as_array().unwrap());
    assert_eq!(&kept[..streamed.len()], streamed.as_slice(), "the streamed states are the repaired bag's first ones");
    // Nothing is lost: the originals stay beside it, and the metadata counts the file.
    assert_eq!(std::fs::read(bag.join("bag_0.mcap.broken")).unwrap().len(), bytes.len() * 3 / 5 + 7);
    assert!(bag.join("metadata.yaml.broken").exists());
    let meta: serde_yaml::Value =
        serde_yaml::from_str(&std::fs::read_to_string(bag.join("metadata.yaml")).unwrap()).unwrap();
    assert_eq!(meta["rosbag2_bagfile_information"]["message_count"].as_u64(), Some(complete));
    assert!(meta["rosbag2_bagfile_information"]["custom_data"]["config"].as_str().is_some(), "custom_data kept");
}
