//! The fuzz corpora as regression tests (issue 9): every input kept in `fuzz/corpus/<target>/`
//! (what libFuzzer found interesting, minimised) and every crash reproducer in
//! `fuzz/regressions/<target>/` goes through the same entry point its fuzz target calls. A
//! panic fails the test and names the file. `launch_scripts/fuzz.sh` grows the corpora.

use interactive_inference::fuzzing;
use std::path::{Path, PathBuf};

fn inputs(target: &str) -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz");
    let mut files: Vec<PathBuf> = ["corpus", "regressions"]
        .iter()
        .filter_map(|kind| std::fs::read_dir(root.join(kind).join(target)).ok())
        .flatten()
        .map(|entry| entry.unwrap().path())
        .filter(|path| path.is_file())
        .collect();
    files.sort();
    files
}

/// Runs `entry` on every kept input of `target`; returns how many there were.
fn replay(target: &str, entry: fn(&[u8])) -> usize {
    let files = inputs(target);
    for file in &files {
        let data = std::fs::read(file).unwrap();
        let outcome = std::panic::catch_unwind(|| entry(&data));
        assert!(outcome.is_ok(), "fuzz input {} panicked", file.display());
    }
    files.len()
}

#[test]
fn config_corpus_replays_without_panic() {
    assert!(replay("config", fuzzing::config_text) > 0, "fuzz/corpus/config is empty");
}

#[test]
fn ros_args_corpus_replays_without_panic() {
    assert!(replay("ros_args", fuzzing::ros_args) > 0, "fuzz/corpus/ros_args is empty");
}

#[test]
fn messages_corpus_replays_without_panic() {
    assert!(replay("messages", fuzzing::messages) > 0, "fuzz/corpus/messages is empty");
}

#[test]
fn mcap_corpus_and_crash_reproducers_replay_without_panic() {
    assert!(replay("mcap", fuzzing::mcap_bytes) > 0, "fuzz/corpus/mcap is empty");
}

#[test]
fn trace_corpus_replays_without_panic() {
    assert!(replay("trace", fuzzing::trace_text) > 0, "fuzz/corpus/trace is empty");
}

/// The attachment record that made mcap 0.26's parser panic (found by the `mcap` target) is
/// now a readable file with no messages, not a crash.
#[test]
fn a_short_attachment_record_is_skipped_not_a_panic() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/regressions/mcap/short_attachment_record.mcap");
    let bytes = std::fs::read(&path).unwrap();
    let read = interactive_inference::bag::messages_of(&bytes, &path);
    assert!(matches!(read, Ok(ref m) if m.messages.is_empty()), "{:?}", read.map(|m| m.messages.len()));
}

/// An uncompressed chunk whose inner record claims more than the chunk holds (an overflow in
/// mcap 0.26's reader, found by the `mcap` target) is reported as damage at the chunk.
#[test]
fn a_chunk_record_that_overruns_its_chunk_is_damage_not_an_overflow() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/regressions/mcap/chunk_record_overrun.mcap");
    let bytes = std::fs::read(&path).unwrap();
    let error = interactive_inference::bag::messages_of(&bytes, &path).map(|m| m.messages.len()).unwrap_err();
    assert!(error.to_string().contains("chunk at byte"), "{error}");
}

/// A record inside a zstd chunk whose length says 1.8 EB (the reader reserved it and aborted,
/// found by the `mcap` target) ends the reading there: the file is reported as damaged or
/// truncated, and nothing is allocated for it.
#[test]
fn a_huge_record_length_inside_a_compressed_chunk_is_not_an_allocation() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/regressions/mcap/compressed_record_huge_length.mcap");
    let bytes = std::fs::read(&path).unwrap();
    match interactive_inference::bag::messages_of(&bytes, &path) {
        Ok(read) => assert!(read.truncated_at.is_some(), "read as whole: {} messages", read.messages.len()),
        Err(error) => assert!(error.to_string().contains(&path.display().to_string()), "{error}"),
    }
}
