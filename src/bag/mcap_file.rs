//! An MCAP file that is complete after every checkpoint (decision 0013).
//!
//! Records wait in memory until [`McapFile::checkpoint`], which writes them together with a
//! fresh data-end record, summary and footer in one positioned write over the previous
//! summary. So the file on disk always ends with a valid footer: a process killed between
//! checkpoints leaves a file that every MCAP reader (seeking or streaming, rosbags included)
//! opens, holding everything up to the last checkpoint.
//!
//! [`Layout::Chunked`] (what rosbag2 writes, and the bags' default) puts each checkpoint's
//! records in one chunk, optionally zstd-compressed, followed by its message indexes; the
//! summary then lists every chunk, so readers can read in time order and seek. With one
//! checkpoint, or unchunked, the bytes equal what the `mcap` crate's writer produces with the
//! same options (tested).

use super::mcap_records::{
    channel_record, chunk_index_record, chunk_record, map_u16, message_index_record, message_record,
    metadata_index_record, metadata_record, op, schema_record, ChannelEntry, ChunkHeader, ChunkIndexEntry,
    MetadataIndexEntry, Record, SchemaEntry, MAGIC,
};
use std::collections::BTreeMap;
use std::fs::File;
use std::io;
use std::os::unix::fs::FileExt;

/// How chunks are compressed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Compression {
    /// Stored as they are (rosbag2's default).
    None,
    /// zstd at level 1 (rosbag2's `zstd_fast` preset uses zstd's fastest levels too).
    Zstd,
    /// LZ4 frames at the default (fastest) level.
    Lz4,
}

impl Compression {
    fn name(self) -> &'static str {
        match self {
            Compression::None => "",
            Compression::Zstd => "zstd",
            Compression::Lz4 => "lz4",
        }
    }
}

/// Where messages go in the data section.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layout {
    /// Every record directly in the data section, no indexes.
    Unchunked,
    /// One chunk per checkpoint, with message indexes and a chunk index in the summary.
    Chunked(Compression),
}

/// The records of the chunk being filled: uncompressed, with what its index needs.
#[derive(Default)]
struct OpenChunk {
    records: Vec<u8>,
    bounds: Option<(u64, u64)>,
    /// Per channel: (log time, offset in `records`) of each message.
    indexes: BTreeMap<u16, Vec<(u64, u64)>>,
}

/// A growing MCAP file; see the module doc.
pub struct McapFile {
    file: File,
    layout: Layout,
    /// End of the data section already on disk.
    committed: u64,
    /// Length of the file on disk (data section, then the last summary and footer).
    on_disk: u64,
    /// Data-section bytes waiting for the next checkpoint (after the chunk is closed).
    pending: Vec<u8>,
    chunk: OpenChunk,
    /// CRC-32 of the data section so far (committed and pending).
    data_crc: crc32fast::Hasher,
    schemas: Vec<SchemaEntry>,
    channels: Vec<ChannelEntry>,
    counts: BTreeMap<u16, u64>,
    bounds: Option<(u64, u64)>,
    chunk_indexes: Vec<ChunkIndexEntry>,
    metadata_indexes: Vec<MetadataIndexEntry>,
}

impl McapFile {
    /// Starts the file (magic and header) and checkpoints, so even an empty file is valid.
    pub fn create(file: File, profile: &str, library: &str, layout: Layout) -> io::Result<Self> {
        let mut me = Self {
            file,
            layout,
            committed: 0,
            on_disk: 0,
            pending: Vec::new(),
            chunk: OpenChunk::default(),
            data_crc: crc32fast::Hasher::new(),
            schemas: Vec::new(),
            channels: Vec::new(),
            counts: BTreeMap::new(),
            bounds: None,
            chunk_indexes: Vec::new(),
            metadata_indexes: Vec::new(),
        };
        let mut start = MAGIC.to_vec();
        Record::default().prefixed(profile.as_bytes()).prefixed(library.as_bytes()).emit(op::HEADER, &mut start);
        me.append_direct(&start)?;
        me.checkpoint()?;
        Ok(me)
    }

    /// File offset the next direct data-section byte will have.
    fn data_position(&self) -> u64 {
        self.committed + self.pending.len() as u64
    }

    /// Appends bytes outside any chunk (closing the open one first).
    fn append_direct(&mut self, bytes: &[u8]) -> io::Result<()> {
        self.close_chunk()?;
        self.data_crc.update(bytes);
        self.pending.extend_from_slice(bytes);
        Ok(())
    }

    /// Appends a schema, channel or message record where the layout puts it.
    fn append_record(&mut self, rec: &[u8]) -> io::Result<()> {
        match self.layout {
            Layout::Unchunked => self.append_direct(rec),
            Layout::Chunked(_) => {
                self.chunk.records.extend_from_slice(rec);
                Ok(())
            }
        }
    }

    /// Moves the open chunk (if it holds anything) into the data section, with its message
    /// indexes, and lists it for the summary.
    fn close_chunk(&mut self) -> io::Result<()> {
        let Layout::Chunked(compression) = self.layout else { return Ok(()) };
        if self.chunk.records.is_empty() {
            return Ok(());
        }
        let chunk = std::mem::take(&mut self.chunk);
        let compressed;
        let stored: &[u8] = match compression {
            Compression::None => &chunk.records,
            Compression::Zstd => {
                compressed = zstd::bulk::compress(&chunk.records, 1)?;
                &compressed
            }
            Compression::Lz4 => {
                let mut encoder = lz4::EncoderBuilder::new().build(Vec::new())?;
                std::io::Write::write_all(&mut encoder, &chunk.records)?;
                let (frame, finished) = encoder.finish();
                finished?;
                compressed = frame;
                &compressed
            }
        };
        let (start_time, end_time) = chunk.bounds.unwrap_or((0, 0));
        let header = ChunkHeader {
            start_time,
            end_time,
            uncompressed_size: chunk.records.len() as u64,
            uncompressed_crc: crc32fast::hash(&chunk.records),
            compression: compression.name(),
        };
        let chunk_offset = self.data_position();
        let begin = self.pending.len();
        chunk_record(&header, stored, &mut self.pending);
        let chunk_length = (self.pending.len() - begin) as u64;
        let mut message_index_offsets = BTreeMap::new();
        for (channel, entries) in &chunk.indexes {
            message_index_offsets.insert(*channel, chunk_offset + (self.pending.len() - begin) as u64);
            message_index_record(*channel, entries, &mut self.pending);
        }
        self.chunk_indexes.push(ChunkIndexEntry {
            start_time,
            end_time,
            chunk_offset,
            chunk_length,
            message_index_offsets,
            message_index_length: (self.pending.len() - begin) as u64 - chunk_length,
            compression: compression.name(),
            compressed_size: stored.len() as u64,
            uncompressed_size: chunk.records.len() as u64,
        });
        self.data_crc.update(&self.pending[begin..]);
        Ok(())
    }

    /// Adds a schema (ids from 1) and returns its id.
    pub fn add_schema(&mut self, name: &str, encoding: &str, data: &[u8]) -> io::Result<u16> {
        let id = self.schemas.len() as u16 + 1;
        let entry = SchemaEntry { id, name: name.into(), encoding: encoding.into(), data: data.to_vec() };
        let mut rec = Vec::new();
        schema_record(&entry, &mut rec);
        self.append_record(&rec)?;
        self.schemas.push(entry);
        Ok(id)
    }

    /// Adds a channel (ids from 1, no metadata) and returns its id.
    #[cfg(test)]
    pub fn add_channel(&mut self, schema_id: u16, topic: &str, message_encoding: &str) -> io::Result<u16> {
        self.add_channel_with(schema_id, topic, message_encoding, Vec::new())
    }

    /// Adds a channel with `metadata` (in the order given) and returns its id.
    pub fn add_channel_with(
        &mut self,
        schema_id: u16,
        topic: &str,
        message_encoding: &str,
        metadata: Vec<(String, String)>,
    ) -> io::Result<u16> {
        let id = self.channels.len() as u16 + 1;
        let entry =
            ChannelEntry { id, schema_id, topic: topic.into(), message_encoding: message_encoding.into(), metadata };
        let mut rec = Vec::new();
        channel_record(&entry, &mut rec);
        self.append_record(&rec)?;
        self.channels.push(entry);
        Ok(id)
    }

    /// Appends a message on a channel from [`Self::add_channel_with`].
    pub fn write_message(
        &mut self,
        channel_id: u16,
        sequence: u32,
        log_time: u64,
        publish_time: u64,
        data: &[u8],
    ) -> io::Result<()> {
        match self.layout {
            Layout::Chunked(_) => {
                let offset = self.chunk.records.len() as u64;
                self.chunk.indexes.entry(channel_id).or_default().push((log_time, offset));
                self.chunk.bounds = Some(widen(self.chunk.bounds, log_time));
                message_record(channel_id, sequence, log_time, publish_time, data, &mut self.chunk.records);
            }
            Layout::Unchunked => {
                let mut rec = Vec::with_capacity(data.len() + 31);
                message_record(channel_id, sequence, log_time, publish_time, data, &mut rec);
                self.append_direct(&rec)?;
            }
        }
        *self.counts.entry(channel_id).or_insert(0) += 1;
        self.bounds = Some(widen(self.bounds, log_time));
        Ok(())
    }

    /// Appends a metadata record (outside any chunk) and lists it in the summary.
    pub fn write_metadata(&mut self, name: &str, entries: &[(String, String)]) -> io::Result<()> {
        self.close_chunk()?;
        let mut rec = Vec::new();
        metadata_record(name, entries, &mut rec);
        let offset = self.data_position();
        self.metadata_indexes.push(MetadataIndexEntry { offset, length: rec.len() as u64, name: name.into() });
        self.append_direct(&rec)
    }

    /// Bytes waiting for the next checkpoint.
    pub fn pending_bytes(&self) -> usize {
        self.pending.len() + self.chunk.records.len()
    }

    /// Writes the pending records (the open chunk closed), a data-end record, the summary and
    /// the footer in one positioned write, after which the file on disk is a complete MCAP.
    pub fn checkpoint(&mut self) -> io::Result<()> {
        self.close_chunk()?;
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
        let mut group = |opcode: u8, start: u64, out: &Vec<u8>| offsets.push((opcode, start, at(out) - start));
        if !self.schemas.is_empty() {
            let start = at(out);
            self.schemas.iter().for_each(|s| schema_record(s, out));
            group(op::SCHEMA, start, out);
        }
        if !self.channels.is_empty() {
            let start = at(out);
            self.channels.iter().for_each(|c| channel_record(c, out));
            group(op::CHANNEL, start, out);
        }
        let start = at(out);
        let (first, last) = self.bounds.unwrap_or((0, 0));
        Record::default()
            .u64(self.counts.values().sum())
            .u16(self.schemas.len() as u16)
            .u32(self.channels.len() as u32)
            .u32(0) // attachments
            .u32(self.metadata_indexes.len() as u32)
            .u32(self.chunk_indexes.len() as u32)
            .u64(first)
            .u64(last)
            .prefixed(&map_u16(&self.counts))
            .emit(op::STATISTICS, out);
        group(op::STATISTICS, start, out);
        if !self.chunk_indexes.is_empty() {
            let start = at(out);
            self.chunk_indexes.iter().for_each(|c| chunk_index_record(c, out));
            group(op::CHUNK_INDEX, start, out);
        }
        if !self.metadata_indexes.is_empty() {
            let start = at(out);
            self.metadata_indexes.iter().for_each(|m| metadata_index_record(m, out));
            group(op::METADATA_INDEX, start, out);
        }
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

fn widen(bounds: Option<(u64, u64)>, t: u64) -> (u64, u64) {
    match bounds {
        None => (t, t),
        Some((a, b)) => (a.min(t), b.max(t)),
    }
}

#[cfg(test)]
#[path = "mcap_file_tests.rs"]
mod tests;
