//! An MCAP file that is complete after every checkpoint (decision 0013).
//!
//! Records wait in memory until [`McapFile::checkpoint`], which writes them together with a
//! fresh data-end record, summary and footer in one positioned write over the previous
//! summary. So the file on disk always ends with a valid footer: a process killed between
//! checkpoints leaves a file that every MCAP reader (seeking or streaming, rosbags included)
//! opens, holding everything up to the last checkpoint. Unchunked, no compression; the bytes
//! equal what the `mcap` crate's writer produces with the same options (tested).

use std::collections::BTreeMap;
use std::fs::File;
use std::io;
use std::os::unix::fs::FileExt;

const MAGIC: &[u8; 8] = b"\x89MCAP0\r\n";

mod op {
    pub const HEADER: u8 = 0x01;
    pub const FOOTER: u8 = 0x02;
    pub const SCHEMA: u8 = 0x03;
    pub const CHANNEL: u8 = 0x04;
    pub const MESSAGE: u8 = 0x05;
    pub const STATISTICS: u8 = 0x0B;
    pub const SUMMARY_OFFSET: u8 = 0x0E;
    pub const DATA_END: u8 = 0x0F;
}

/// Little-endian record encoding.
#[derive(Default)]
struct Record(Vec<u8>);

impl Record {
    fn u16(mut self, v: u16) -> Self {
        self.0.extend_from_slice(&v.to_le_bytes());
        self
    }
    fn u32(mut self, v: u32) -> Self {
        self.0.extend_from_slice(&v.to_le_bytes());
        self
    }
    fn u64(mut self, v: u64) -> Self {
        self.0.extend_from_slice(&v.to_le_bytes());
        self
    }
    fn bytes(mut self, v: &[u8]) -> Self {
        self.0.extend_from_slice(v);
        self
    }
    /// A length-prefixed (u32) byte run: MCAP strings, byte arrays and maps.
    fn prefixed(self, v: &[u8]) -> Self {
        self.u32(v.len() as u32).bytes(v)
    }
    fn emit(self, opcode: u8, out: &mut Vec<u8>) {
        out.push(opcode);
        out.extend_from_slice(&(self.0.len() as u64).to_le_bytes());
        out.extend_from_slice(&self.0);
    }
}

struct SchemaEntry {
    id: u16,
    name: String,
    encoding: String,
    data: Vec<u8>,
}

struct ChannelEntry {
    id: u16,
    schema_id: u16,
    topic: String,
    message_encoding: String,
    metadata: Vec<(String, String)>,
}

/// A growing MCAP file; see the module doc.
pub struct McapFile {
    file: File,
    /// End of the data section already on disk.
    committed: u64,
    /// Length of the file on disk (data section, then the last summary and footer).
    on_disk: u64,
    pending: Vec<u8>,
    /// CRC-32 of the data section so far (committed and pending).
    data_crc: crc32fast::Hasher,
    schemas: Vec<SchemaEntry>,
    channels: Vec<ChannelEntry>,
    counts: BTreeMap<u16, u64>,
    bounds: Option<(u64, u64)>,
}

fn map_u16(entries: &BTreeMap<u16, u64>) -> Vec<u8> {
    entries.iter().flat_map(|(k, v)| k.to_le_bytes().into_iter().chain(v.to_le_bytes())).collect()
}

impl McapFile {
    /// Starts the file (magic and header) and checkpoints, so even an empty file is valid.
    pub fn create(file: File, profile: &str, library: &str) -> io::Result<Self> {
        let mut me = Self {
            file,
            committed: 0,
            on_disk: 0,
            pending: Vec::new(),
            data_crc: crc32fast::Hasher::new(),
            schemas: Vec::new(),
            channels: Vec::new(),
            counts: BTreeMap::new(),
            bounds: None,
        };
        let mut start = MAGIC.to_vec();
        Record::default().prefixed(profile.as_bytes()).prefixed(library.as_bytes()).emit(op::HEADER, &mut start);
        me.append(&start);
        me.checkpoint()?;
        Ok(me)
    }

    fn append(&mut self, bytes: &[u8]) {
        self.data_crc.update(bytes);
        self.pending.extend_from_slice(bytes);
    }

    /// Adds a schema (ids from 1) and returns its id.
    pub fn add_schema(&mut self, name: &str, encoding: &str, data: &[u8]) -> u16 {
        let id = self.schemas.len() as u16 + 1;
        let entry = SchemaEntry { id, name: name.into(), encoding: encoding.into(), data: data.to_vec() };
        let mut rec = Vec::new();
        schema_record(&entry, &mut rec);
        self.append(&rec);
        self.schemas.push(entry);
        id
    }

    /// Adds a channel (ids from 1, no metadata) and returns its id.
    #[cfg(test)]
    pub fn add_channel(&mut self, schema_id: u16, topic: &str, message_encoding: &str) -> u16 {
        self.add_channel_with(schema_id, topic, message_encoding, Vec::new())
    }

    /// Adds a channel with `metadata` (in the order given) and returns its id.
    pub fn add_channel_with(
        &mut self,
        schema_id: u16,
        topic: &str,
        message_encoding: &str,
        metadata: Vec<(String, String)>,
    ) -> u16 {
        let id = self.channels.len() as u16 + 1;
        let entry =
            ChannelEntry { id, schema_id, topic: topic.into(), message_encoding: message_encoding.into(), metadata };
        let mut rec = Vec::new();
        channel_record(&entry, &mut rec);
        self.append(&rec);
        self.channels.push(entry);
        id
    }

    /// Appends a message on a channel from [`Self::add_channel`].
    pub fn write_message(&mut self, channel_id: u16, sequence: u32, log_time: u64, publish_time: u64, data: &[u8]) {
        let mut rec = Vec::with_capacity(data.len() + 40);
        Record::default()
            .u16(channel_id)
            .u32(sequence)
            .u64(log_time)
            .u64(publish_time)
            .bytes(data)
            .emit(op::MESSAGE, &mut rec);
        self.append(&rec);
        *self.counts.entry(channel_id).or_insert(0) += 1;
        self.bounds = Some(match self.bounds {
            None => (log_time, log_time),
            Some((a, b)) => (a.min(log_time), b.max(log_time)),
        });
    }

    /// Bytes waiting for the next checkpoint.
    pub fn pending_bytes(&self) -> usize {
        self.pending.len()
    }

    /// Writes the pending records, a data-end record, the summary and the footer in one
    /// positioned write, after which the file on disk is a complete MCAP.
    pub fn checkpoint(&mut self) -> io::Result<()> {
        let mut tail = std::mem::take(&mut self.pending);
        let data_end = self.committed + tail.len() as u64;
        Record::default().u32(self.data_crc.clone().finalize()).emit(op::DATA_END, &mut tail);
        let summary_start = self.committed + tail.len() as u64;
        self.summary_and_footer(summary_start, &mut tail);
        self.file.write_all_at(&tail, self.committed)?;
        let end = self.committed + tail.len() as u64;
        if end < self.on_disk {
            // The summary never shrinks, but a stale tail past the footer would hide it.
            self.file.set_len(end)?;
        }
        self.on_disk = end;
        self.committed = data_end;
        Ok(())
    }

    /// Forces the file's data to the storage device (for power loss; a killed process needs
    /// only [`Self::checkpoint`]).
    pub fn sync(&self) -> io::Result<()> {
        self.file.sync_data()
    }

    fn summary_and_footer(&self, summary_start: u64, out: &mut Vec<u8>) {
        let begin = out.len();
        let at = |out: &Vec<u8>| summary_start + (out.len() - begin) as u64;
        let mut offsets = Vec::new();
        let group = |opcode: u8, start: u64, out: &Vec<u8>| (opcode, start, at(out) - start);
        if !self.schemas.is_empty() {
            let start = at(out);
            for s in &self.schemas {
                schema_record(s, out);
            }
            offsets.push(group(op::SCHEMA, start, out));
        }
        if !self.channels.is_empty() {
            let start = at(out);
            for c in &self.channels {
                channel_record(c, out);
            }
            offsets.push(group(op::CHANNEL, start, out));
        }
        let start = at(out);
        let (first, last) = self.bounds.unwrap_or((0, 0));
        Record::default()
            .u64(self.counts.values().sum())
            .u16(self.schemas.len() as u16)
            .u32(self.channels.len() as u32)
            .u32(0) // attachments
            .u32(0) // metadata records
            .u32(0) // chunks
            .u64(first)
            .u64(last)
            .prefixed(&map_u16(&self.counts))
            .emit(op::STATISTICS, out);
        offsets.push(group(op::STATISTICS, start, out));
        let offsets_start = at(out);
        for (opcode, start, length) in offsets {
            Record(vec![opcode]).u64(start).u64(length).emit(op::SUMMARY_OFFSET, out);
        }
        // The footer: summary start, summary-offset start, then a CRC over the summary and
        // the footer up to the CRC itself (its declared length includes the CRC).
        out.push(op::FOOTER);
        out.extend_from_slice(&20u64.to_le_bytes());
        out.extend_from_slice(&summary_start.to_le_bytes());
        out.extend_from_slice(&offsets_start.to_le_bytes());
        let crc = crc32fast::hash(&out[begin..]);
        out.extend_from_slice(&crc.to_le_bytes());
        out.extend_from_slice(MAGIC);
    }
}

fn schema_record(s: &SchemaEntry, out: &mut Vec<u8>) {
    Record::default()
        .u16(s.id)
        .prefixed(s.name.as_bytes())
        .prefixed(s.encoding.as_bytes())
        .prefixed(&s.data)
        .emit(op::SCHEMA, out);
}

fn channel_record(c: &ChannelEntry, out: &mut Vec<u8>) {
    Record::default()
        .u16(c.id)
        .u16(c.schema_id)
        .prefixed(c.topic.as_bytes())
        .prefixed(c.message_encoding.as_bytes())
        .prefixed(&string_map(&c.metadata))
        .emit(op::CHANNEL, out);
}

/// An MCAP `Map<string, string>` body: each key and value length-prefixed.
fn string_map(entries: &[(String, String)]) -> Vec<u8> {
    let mut out = Vec::new();
    for (k, v) in entries {
        for s in [k, v] {
            out.extend_from_slice(&(s.len() as u32).to_le_bytes());
            out.extend_from_slice(s.as_bytes());
        }
    }
    out
}

#[cfg(test)]
mod tests {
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

    fn with_mcap_crate(msgs: &[Msg]) -> Vec<u8> {
        let mut w = mcap::WriteOptions::new()
            .profile("ros2")
            .library("lib")
            .compression(None)
            .use_chunks(false)
            .create(Cursor::new(Vec::new()))
            .unwrap();
        let schemas: Vec<u16> = SCHEMAS.iter().map(|(n, d)| w.add_schema(n, "ros2msg", d).unwrap()).collect();
        let channels: Vec<u16> =
            TOPICS.iter().map(|(t, s)| w.add_channel(schemas[*s], t, "cdr", &BTreeMap::new()).unwrap()).collect();
        for (c, seq, t, data) in msgs {
            let header = mcap::records::MessageHeader {
                channel_id: channels[*c],
                sequence: *seq,
                log_time: *t,
                publish_time: *t,
            };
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
        let expected = with_mcap_crate(&msgs);
        for every in [1, 5, 40, 1000] {
            let path = temp(&format!("eq{every}"));
            let mut f = McapFile::create(File::create(&path).unwrap(), "ros2", "lib").unwrap();
            let schemas: Vec<u16> = SCHEMAS.iter().map(|(n, d)| f.add_schema(n, "ros2msg", d)).collect();
            let channels: Vec<u16> = TOPICS.iter().map(|(t, s)| f.add_channel(schemas[*s], t, "cdr")).collect();
            for (i, (c, seq, t, data)) in msgs.iter().enumerate() {
                f.write_message(channels[*c], *seq, *t, *t, data);
                if i % every == 0 {
                    f.checkpoint().unwrap();
                }
            }
            f.checkpoint().unwrap();
            assert_eq!(std::fs::read(&path).unwrap(), expected, "checkpoint every {every}");
            std::fs::remove_file(&path).unwrap();
        }
    }

    #[test]
    fn after_every_checkpoint_the_file_on_disk_is_a_complete_mcap() {
        let path = temp("complete");
        let mut f = McapFile::create(File::create(&path).unwrap(), "ros2", "lib").unwrap();
        let summary =
            mcap::Summary::read(&std::fs::read(&path).unwrap()).unwrap().expect("an empty file has a summary");
        assert_eq!(summary.stats.map(|s| s.message_count), Some(0));
        let schema = f.add_schema("p/msg/A", "ros2msg", b"int32 x\n");
        let channel = f.add_channel(schema, "/a", "cdr");
        for round in 1..=4u64 {
            for i in 0..round {
                f.write_message(channel, i as u32, round * 100 + i, round * 100 + i, &[round as u8, i as u8]);
            }
            // Not yet on disk: the file still holds the previous checkpoint, complete.
            let before = std::fs::read(&path).unwrap();
            let n_before = mcap::MessageStream::new(&before).unwrap().count() as u64;
            assert_eq!(n_before, (1..round).sum::<u64>());
            f.checkpoint().unwrap();
            let bytes = std::fs::read(&path).unwrap();
            let summary = mcap::Summary::read(&bytes).unwrap().expect("summary after a checkpoint");
            let stats = summary.stats.unwrap();
            assert_eq!(stats.message_count, (1..=round).sum::<u64>());
            assert_eq!(stats.message_end_time, round * 100 + round - 1);
            let read: Vec<_> = mcap::MessageStream::new(&bytes).unwrap().map(|m| m.unwrap().data.to_vec()).collect();
            assert_eq!(read.len() as u64, stats.message_count);
            assert_eq!(read.last().unwrap(), &vec![round as u8, (round - 1) as u8]);
        }
        std::fs::remove_file(&path).unwrap();
    }
}
