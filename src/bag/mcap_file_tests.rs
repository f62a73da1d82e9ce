//! Tests of [`super`] (the checkpointed MCAP writer), against the `mcap` crate's writer and
//! readers.

use super::*;
use std::io::Cursor;

type Msg = (usize, u32, u64, Vec<u8>);

fn messages() -> Vec<Msg> {
    (0..40u32)
        .map(|i| ((i as usize * 7) % 3, i + 1, 1_000 + u64::from(i) * 13, vec![i as u8; (i % 9) as usize]))
        .collect()
}

const TOPICS: [(&str, usize); 3] = [("/a", 0), ("/b", 1), ("/c", 0)];
const SCHEMAS: [(&str, &[u8]); 2] = [("p/msg/A", b"int32 x\n"), ("p/msg/B", b"string s\n")];

fn with_mcap_crate(msgs: &[Msg], chunks: bool) -> Vec<u8> {
    let mut w = mcap::WriteOptions::new()
        .profile("ros2")
        .library("lib")
        .compression(None)
        .use_chunks(chunks)
        .chunk_size(None)
        .create(Cursor::new(Vec::new()))
        .unwrap();
    let schemas: Vec<u16> = SCHEMAS.iter().map(|(n, d)| w.add_schema(n, "ros2msg", d).unwrap()).collect();
    let channels: Vec<u16> =
        TOPICS.iter().map(|(t, s)| w.add_channel(schemas[*s], t, "cdr", &BTreeMap::new()).unwrap()).collect();
    for (c, seq, t, data) in msgs {
        let header =
            mcap::records::MessageHeader { channel_id: channels[*c], sequence: *seq, log_time: *t, publish_time: *t };
        w.write_to_known_channel(&header, data).unwrap();
    }
    w.finish().unwrap();
    w.into_inner().into_inner()
}

fn temp(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("ii-mcap-{name}-{}", std::process::id()))
}

#[test]
fn bytes_equal_the_mcap_crate_writer_whatever_the_checkpoints() {
    let msgs = messages();
    let expected = with_mcap_crate(&msgs, false);
    for every in [1, 5, 40, 1000] {
        let path = temp(&format!("eq{every}"));
        let mut f = McapFile::create(File::create(&path).unwrap(), "ros2", "lib", Layout::Unchunked).unwrap();
        let schemas: Vec<u16> = SCHEMAS.iter().map(|(n, d)| f.add_schema(n, "ros2msg", d).unwrap()).collect();
        let channels: Vec<u16> = TOPICS.iter().map(|(t, s)| f.add_channel(schemas[*s], t, "cdr").unwrap()).collect();
        for (i, (c, seq, t, data)) in msgs.iter().enumerate() {
            f.write_message(channels[*c], *seq, *t, *t, data).unwrap();
            if i % every == 0 {
                f.checkpoint().unwrap();
            }
        }
        f.checkpoint().unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), expected, "checkpoint every {every}");
        std::fs::remove_file(&path).unwrap();
    }
}

const LAYOUTS: [Layout; 4] = [
    Layout::Unchunked,
    Layout::Chunked(Compression::None),
    Layout::Chunked(Compression::Zstd),
    Layout::Chunked(Compression::Lz4),
];

#[test]
fn after_every_checkpoint_the_file_on_disk_is_a_complete_mcap() {
    for layout in LAYOUTS {
        complete_after_every_checkpoint(layout);
    }
}

fn complete_after_every_checkpoint(layout: Layout) {
    let path = temp(&format!("complete-{layout:?}"));
    let mut f = McapFile::create(File::create(&path).unwrap(), "ros2", "lib", layout).unwrap();
    let summary = mcap::Summary::read(&std::fs::read(&path).unwrap()).unwrap().expect("an empty file has a summary");
    assert_eq!(summary.stats.map(|s| s.message_count), Some(0));
    let schema = f.add_schema("p/msg/A", "ros2msg", b"int32 x\n").unwrap();
    let channel = f.add_channel(schema, "/a", "cdr").unwrap();
    for round in 1..=4u64 {
        for i in 0..round {
            f.write_message(channel, i as u32, round * 100 + i, round * 100 + i, &[round as u8, i as u8]).unwrap();
        }
        // Not yet on disk: the file still holds the previous checkpoint, complete.
        let before = std::fs::read(&path).unwrap();
        let n_before = mcap::MessageStream::new(&before).unwrap().count() as u64;
        assert_eq!(n_before, (1..round).sum::<u64>());
        f.checkpoint().unwrap();
        let bytes = std::fs::read(&path).unwrap();
        let summary = mcap::Summary::read(&bytes).unwrap().expect("summary after a checkpoint");
        let stats = summary.stats.clone().unwrap();
        assert_eq!(stats.message_count, (1..=round).sum::<u64>());
        assert_eq!(stats.message_end_time, round * 100 + round - 1);
        let read: Vec<_> = mcap::MessageStream::new(&bytes).unwrap().map(|m| m.unwrap().data.to_vec()).collect();
        assert_eq!(read.len() as u64, stats.message_count);
        assert_eq!(read.last().unwrap(), &vec![round as u8, (round - 1) as u8]);
        let chunks = summary.chunk_indexes.len() as u64;
        assert_eq!(chunks, if layout == Layout::Unchunked { 0 } else { round }, "{layout:?}: one chunk per checkpoint");
        // Indexed reading: every chunk's messages through its summary entry and indexes.
        let mut indexed = Vec::new();
        for chunk in &summary.chunk_indexes {
            for m in summary.read_message_indexes(&bytes, chunk).unwrap().values().flatten() {
                indexed.push(summary.seek_message(&bytes, chunk, m).unwrap().data.to_vec());
            }
        }
        if layout != Layout::Unchunked {
            assert_eq!(indexed.len() as u64, stats.message_count, "{layout:?}: every message indexed");
        }
    }
    std::fs::remove_file(&path).unwrap();
}

#[test]
fn one_chunk_equals_the_mcap_crate_chunked_writer() {
    let msgs = messages();
    let expected = with_mcap_crate(&msgs, true);
    let path = temp("chunked-eq");
    let mut f =
        McapFile::create(File::create(&path).unwrap(), "ros2", "lib", Layout::Chunked(Compression::None)).unwrap();
    let schemas: Vec<u16> = SCHEMAS.iter().map(|(n, d)| f.add_schema(n, "ros2msg", d).unwrap()).collect();
    let channels: Vec<u16> = TOPICS.iter().map(|(t, s)| f.add_channel(schemas[*s], t, "cdr").unwrap()).collect();
    for (c, seq, t, data) in &msgs {
        f.write_message(channels[*c], *seq, *t, *t, data).unwrap();
    }
    f.checkpoint().unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), expected);
    std::fs::remove_file(&path).unwrap();
}

#[test]
fn a_metadata_record_is_listed_in_the_summary_and_read_back() {
    for layout in LAYOUTS {
        let path = temp(&format!("meta-{layout:?}"));
        let mut f = McapFile::create(File::create(&path).unwrap(), "ros2", "lib", layout).unwrap();
        let schema = f.add_schema("p/msg/A", "ros2msg", b"int32 x\n").unwrap();
        let channel = f.add_channel(schema, "/a", "cdr").unwrap();
        f.write_message(channel, 1, 5, 5, &[1]).unwrap();
        f.write_metadata("rosbag2", &[("serialized_metadata".into(), "a: 1\n".into())]).unwrap();
        f.checkpoint().unwrap();
        let bytes = std::fs::read(&path).unwrap();
        let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
        assert_eq!(summary.metadata_indexes.len(), 1, "{layout:?}");
        let meta = mcap::read::metadata(&bytes, &summary.metadata_indexes[0]).unwrap();
        assert_eq!(meta.name, "rosbag2");
        assert_eq!(meta.metadata.get("serialized_metadata").map(String::as_str), Some("a: 1\n"));
        assert_eq!(mcap::MessageStream::new(&bytes).unwrap().count(), 1, "{layout:?}");
        std::fs::remove_file(&path).unwrap();
    }
}
