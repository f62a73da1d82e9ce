//! Damaged and hostile bags (issue 9): files that are not MCAP, flipped bits, cut files,
//! contradictory messages and metadata that points outside the bag. `analyze` reports each
//! with its location and exits 2 (or warns, for a truncated file it can still read); `repair`
//! never loses a byte and never writes outside the bag.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin(args: &[&str], path: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_interactive_inference"))
        .env("RUST_LOG", "warn")
        .args(args)
        .arg(path)
        .output()
        .unwrap()
}

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

/// A fresh simulated bag of 1 run × 6 trials in `tag`'s scratch directory.
fn bag(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ii-integrity-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let ok = Command::new(env!("CARGO_BIN_EXE_interactive_inference"))
        .env("RUST_LOG", "warn")
        .args(["simulate", "--runs", "1", "--trials", "6", "--config"])
        .arg(common::config("sim2_leader_red.yaml"))
        .arg("--out")
        .arg(dir.join("run"))
        .arg("--bag")
        .arg(dir.join("bag"))
        .status()
        .unwrap();
    assert!(ok.success());
    dir.join("bag")
}

#[test]
fn files_that_are_not_mcap_are_errors() {
    let b = bag("junk");
    let file = b.join("bag_0.mcap");
    for (content, says) in [
        (Vec::new(), "empty"),
        (b"\x89MCAP0\r".to_vec(), "7 bytes without the MCAP magic"),
        (b"PK\x03\x04 a zip file".to_vec(), "without the MCAP magic"),
        (vec![0x5a; 4096], "4096 bytes without the MCAP magic"),
    ] {
        std::fs::write(&file, content).unwrap();
        let a = bin(&["analyze"], &b);
        assert_eq!(a.status.code(), Some(2), "{}", text(&a));
        assert!(text(&a).contains("not an MCAP file") && text(&a).contains(says), "{}", text(&a));
        // repair refuses too, and keeps the file as it was.
        let before = std::fs::read(&file).unwrap();
        let r = bin(&["repair"], &b);
        assert_eq!(r.status.code(), Some(2), "{}", text(&r));
        assert_eq!(std::fs::read(&file).unwrap(), before);
        assert!(!b.join("bag_0.mcap.broken").exists());
    }
}

#[test]
fn a_flipped_bit_is_a_crc_error_in_analyze_repair_and_replay() {
    let b = bag("flip");
    let file = b.join("bag_0.mcap");
    let mut bytes = std::fs::read(&file).unwrap();
    let at = bytes.len() / 3;
    bytes[at] ^= 0x04;
    std::fs::write(&file, &bytes).unwrap();
    for cmd in [&["analyze"][..], &["repair"][..], &["replay", "--discovery-timeout", "1"][..]] {
        let o = bin(cmd, &b);
        assert_eq!(o.status.code(), Some(2), "{cmd:?}: {}", text(&o));
        assert!(text(&o).contains("data section CRC mismatch"), "{cmd:?}: {}", text(&o));
    }
}

#[test]
fn a_cut_bag_is_read_to_its_last_complete_record_with_a_warning() {
    let b = bag("cut");
    let file = b.join("bag_0.mcap");
    let bytes = std::fs::read(&file).unwrap();
    std::fs::write(&file, &bytes[..bytes.len() / 2 + 5]).unwrap();
    let a = bin(&["analyze"], &b);
    assert!(a.status.success(), "{}", text(&a));
    let said = text(&a);
    assert!(said.contains("truncated at byte") && said.contains("complete trials read before it"), "{said}");
    let trials = std::fs::read_to_string(b.join("analysis/trials.csv")).unwrap();
    let n = trials.lines().count() - 1;
    assert!((1..6).contains(&n), "{n} trials from half a bag");
    assert!(said.contains(&format!("{n} complete trials")), "{said}");
}

#[test]
fn repair_stays_inside_the_bag_and_keeps_every_original_byte() {
    let b = bag("paths");
    let meta = std::fs::read_to_string(b.join("metadata.yaml")).unwrap();
    let outside = b.parent().unwrap().join("precious.mcap");
    std::fs::write(&outside, b"not yours").unwrap();
    for listed in [outside.display().to_string(), "../precious.mcap".to_string()] {
        std::fs::write(b.join("metadata.yaml"), meta.replace("bag_0.mcap", &listed)).unwrap();
        let r = bin(&["repair"], &b);
        assert_eq!(r.status.code(), Some(2), "{}", text(&r));
        assert!(text(&r).contains("not a file inside the bag directory"), "{}", text(&r));
        let a = bin(&["analyze"], &b);
        assert_eq!(a.status.code(), Some(2), "{}", text(&a));
    }
    std::os::unix::fs::symlink(&outside, b.join("link.mcap")).unwrap();
    std::fs::write(b.join("metadata.yaml"), meta.replace("bag_0.mcap", "link.mcap")).unwrap();
    let r = bin(&["repair"], &b);
    assert!(text(&r).contains("leads out of the bag directory"), "{}", text(&r));
    assert_eq!(std::fs::read(&outside).unwrap(), b"not yours", "a file outside the bag is untouched");
    assert!(b.join("bag_0.mcap").exists() && !b.join("bag_0.mcap.broken").exists());

    // A data file named as rosbag2 names them, cut short: repaired in place, originals kept.
    std::fs::remove_file(b.join("link.mcap")).unwrap();
    std::fs::rename(b.join("bag_0.mcap"), b.join("session_0.mcap")).unwrap();
    std::fs::write(b.join("metadata.yaml"), meta.replace("bag_0.mcap", "session_0.mcap")).unwrap();
    let full = std::fs::read(b.join("session_0.mcap")).unwrap();
    let cut = &full[..full.len() * 2 / 3];
    std::fs::write(b.join("session_0.mcap"), cut).unwrap();
    std::fs::write(b.join("bag_0.mcap"), b"someone else's file").unwrap();
    let r = bin(&["repair"], &b);
    assert!(r.status.success(), "{}", text(&r));
    assert_eq!(std::fs::read(b.join("session_0.mcap.broken")).unwrap(), cut, "the original, byte for byte");
    assert_eq!(std::fs::read(b.join("bag_0.mcap")).unwrap(), b"someone else's file");
    assert!(bin(&["analyze"], &b).status.success());
    assert!(std::fs::read_to_string(b.join("metadata.yaml")).unwrap().contains("session_0.mcap"));

    // Without metadata.yaml, the lone MCAP file is found and the metadata rebuilt from it.
    std::fs::remove_file(b.join("bag_0.mcap")).unwrap();
    std::fs::remove_file(b.join("session_0.mcap.broken")).unwrap();
    std::fs::remove_file(b.join("metadata.yaml.broken")).unwrap();
    std::fs::remove_file(b.join("metadata.yaml")).unwrap();
    let r = bin(&["repair"], &b);
    assert!(r.status.success(), "{}", text(&r));
    let a = bin(&["analyze"], &b);
    assert!(a.status.success(), "the rebuilt metadata names the experiment: {}", text(&a));
}

/// A copy of bag `b` whose messages are `edit`ed (same metadata).
fn edited(b: &Path, tag: &str, edit: impl Fn(&mut Vec<interactive_inference::bag::RawMessage>)) -> PathBuf {
    let recorded = interactive_inference::bag::read_messages(b).unwrap();
    let mut messages = recorded.messages;
    edit(&mut messages);
    let meta: serde_yaml::Value =
        serde_yaml::from_str(&std::fs::read_to_string(b.join("metadata.yaml")).unwrap()).unwrap();
    let custom = meta["rosbag2_bagfile_information"]["custom_data"]
        .as_mapping()
        .unwrap()
        .iter()
        .map(|(k, v)| (k.as_str().unwrap().to_string(), v.as_str().unwrap().to_string()))
        .collect();
    let dir = b.with_file_name(tag);
    let mut w = interactive_inference::bag::BagWriter::create(&dir, custom).unwrap();
    for m in &messages {
        w.write_serialized(m.topic(), (&m.channel.type_name, &m.channel.schema), m.log_time, &m.data).unwrap();
    }
    w.finish().unwrap();
    dir
}

#[test]
fn messages_that_contradict_each_other_are_errors_naming_the_message() {
    let b = bag("impossible");
    // A world state dropped from the middle of a trial: a step out of order.
    let gap = edited(&b, "gap", |ms| {
        let i = ms.iter().enumerate().filter(|(_, m)| m.topic() == "/world/state").nth(2).unwrap().0;
        ms.remove(i);
    });
    let a = bin(&["analyze"], &gap);
    assert_eq!(a.status.code(), Some(2), "{}", text(&a));
    assert!(
        text(&a).contains("(/world/state, log time") && text(&a).contains("step 4 of run 1 trial 1 follows step 2"),
        "{}",
        text(&a)
    );
    // The same outcome twice.
    let twice = edited(&b, "twice", |ms| {
        let o = ms.iter().find(|m| m.topic() == "/world/outcome").unwrap().clone();
        ms.push(o);
    });
    let a = bin(&["analyze"], &twice);
    assert_eq!(a.status.code(), Some(2), "{}", text(&a));
    assert!(text(&a).contains("a second outcome of run 1 trial 1"), "{}", text(&a));
}
