//! MCAP record encoding for [`super::mcap_file`]: opcodes, little-endian fields and the
//! records the writer emits (the MCAP specification's layouts).

use std::collections::BTreeMap;

pub(super) const MAGIC: &[u8; 8] = b"\x89MCAP0\r\n";

pub(super) mod op {
    pub const HEADER: u8 = 0x01;
    pub const FOOTER: u8 = 0x02;
    pub const SCHEMA: u8 = 0x03;
    pub const CHANNEL: u8 = 0x04;
    pub const MESSAGE: u8 = 0x05;
    pub const CHUNK: u8 = 0x06;
    pub const MESSAGE_INDEX: u8 = 0x07;
    pub const CHUNK_INDEX: u8 = 0x08;
    pub const STATISTICS: u8 = 0x0B;
    pub const METADATA: u8 = 0x0C;
    pub const METADATA_INDEX: u8 = 0x0D;
    pub const SUMMARY_OFFSET: u8 = 0x0E;
    pub const DATA_END: u8 = 0x0F;
}

/// Little-endian record encoding.
#[derive(Default)]
pub(super) struct Record(pub(super) Vec<u8>);

impl Record {
    pub(super) fn u16(mut self, v: u16) -> Self {
        self.0.extend_from_slice(&v.to_le_bytes());
        self
    }
    pub(super) fn u32(mut self, v: u32) -> Self {
        self.0.extend_from_slice(&v.to_le_bytes());
        self
    }
    pub(super) fn u64(mut self, v: u64) -> Self {
        self.0.extend_from_slice(&v.to_le_bytes());
        self
    }
    pub(super) fn bytes(mut self, v: &[u8]) -> Self {
        self.0.extend_from_slice(v);
        self
    }
    /// A length-prefixed (u32) byte run: MCAP strings, byte arrays and maps.
    pub(super) fn prefixed(self, v: &[u8]) -> Self {
        self.u32(v.len() as u32).bytes(v)
    }
    pub(super) fn emit(self, opcode: u8, out: &mut Vec<u8>) {
        out.push(opcode);
        out.extend_from_slice(&(self.0.len() as u64).to_le_bytes());
        out.extend_from_slice(&self.0);
    }
}

pub(super) struct SchemaEntry {
    pub(super) id: u16,
    pub(super) name: String,
    pub(super) encoding: String,
    pub(super) data: Vec<u8>,
}

pub(super) struct ChannelEntry {
    pub(super) id: u16,
    pub(super) schema_id: u16,
    pub(super) topic: String,
    pub(super) message_encoding: String,
    pub(super) metadata: Vec<(String, String)>,
}

/// A chunk's entry in the summary.
pub(super) struct ChunkIndexEntry {
    pub(super) start_time: u64,
    pub(super) end_time: u64,
    pub(super) chunk_offset: u64,
    pub(super) chunk_length: u64,
    pub(super) message_index_offsets: BTreeMap<u16, u64>,
    pub(super) message_index_length: u64,
    pub(super) compression: &'static str,
    pub(super) compressed_size: u64,
    pub(super) uncompressed_size: u64,
}

/// A metadata record's entry in the summary.
pub(super) struct MetadataIndexEntry {
    pub(super) offset: u64,
    pub(super) length: u64,
    pub(super) name: String,
}

pub(super) fn schema_record(s: &SchemaEntry, out: &mut Vec<u8>) {
    Record::default()
        .u16(s.id)
        .prefixed(s.name.as_bytes())
        .prefixed(s.encoding.as_bytes())
        .prefixed(&s.data)
        .emit(op::SCHEMA, out);
}

pub(super) fn channel_record(c: &ChannelEntry, out: &mut Vec<u8>) {
    Record::default()
        .u16(c.id)
        .u16(c.schema_id)
        .prefixed(c.topic.as_bytes())
        .prefixed(c.message_encoding.as_bytes())
        .prefixed(&string_map(&c.metadata))
        .emit(op::CHANNEL, out);
}

/// Appends a message record to `out` (no intermediate buffer: this runs once per message).
pub(super) fn message_record(
    channel_id: u16,
    sequence: u32,
    log_time: u64,
    publish_time: u64,
    data: &[u8],
    out: &mut Vec<u8>,
) {
    out.push(op::MESSAGE);
    out.extend_from_slice(&((2 + 4 + 8 + 8 + data.len()) as u64).to_le_bytes());
    out.extend_from_slice(&channel_id.to_le_bytes());
    out.extend_from_slice(&sequence.to_le_bytes());
    out.extend_from_slice(&log_time.to_le_bytes());
    out.extend_from_slice(&publish_time.to_le_bytes());
    out.extend_from_slice(data);
}

pub(super) fn metadata_record(name: &str, entries: &[(String, String)], out: &mut Vec<u8>) {
    Record::default().prefixed(name.as_bytes()).prefixed(&string_map(entries)).emit(op::METADATA, out);
}

/// A chunk record around `records` (already compressed as `compression` says).
pub(super) struct ChunkHeader<'a> {
    pub(super) start_time: u64,
    pub(super) end_time: u64,
    pub(super) uncompressed_size: u64,
    pub(super) uncompressed_crc: u32,
    pub(super) compression: &'a str,
}

pub(super) fn chunk_record(h: &ChunkHeader<'_>, records: &[u8], out: &mut Vec<u8>) {
    // Written field by field: a chunk holds megabytes, which a `Record` would copy twice.
    let header_len = 8 + 8 + 8 + 4 + 4 + h.compression.len() + 8;
    out.reserve(9 + header_len + records.len());
    out.push(op::CHUNK);
    out.extend_from_slice(&((header_len + records.len()) as u64).to_le_bytes());
    out.extend_from_slice(&h.start_time.to_le_bytes());
    out.extend_from_slice(&h.end_time.to_le_bytes());
    out.extend_from_slice(&h.uncompressed_size.to_le_bytes());
    out.extend_from_slice(&h.uncompressed_crc.to_le_bytes());
    out.extend_from_slice(&(h.compression.len() as u32).to_le_bytes());
    out.extend_from_slice(h.compression.as_bytes());
    out.extend_from_slice(&(records.len() as u64).to_le_bytes());
    out.extend_from_slice(records);
}

/// A message index: (log time, offset in the chunk's uncompressed records) per message.
pub(super) fn message_index_record(channel_id: u16, entries: &[(u64, u64)], out: &mut Vec<u8>) {
    let body: Vec<u8> = entries.iter().flat_map(|(t, o)| t.to_le_bytes().into_iter().chain(o.to_le_bytes())).collect();
    Record::default().u16(channel_id).prefixed(&body).emit(op::MESSAGE_INDEX, out);
}

pub(super) fn chunk_index_record(c: &ChunkIndexEntry, out: &mut Vec<u8>) {
    let offsets: Vec<u8> =
        c.message_index_offsets.iter().flat_map(|(k, v)| k.to_le_bytes().into_iter().chain(v.to_le_bytes())).collect();
    Record::default()
        .u64(c.start_time)
        .u64(c.end_time)
        .u64(c.chunk_offset)
        .u64(c.chunk_length)
        .prefixed(&offsets)
        .u64(c.message_index_length)
        .prefixed(c.compression.as_bytes())
        .u64(c.compressed_size)
        .u64(c.uncompressed_size)
        .emit(op::CHUNK_INDEX, out);
}

pub(super) fn metadata_index_record(m: &MetadataIndexEntry, out: &mut Vec<u8>) {
    Record::default().u64(m.offset).u64(m.length).prefixed(m.name.as_bytes()).emit(op::METADATA_INDEX, out);
}

/// An MCAP `Map<uint16, uint64>` body.
pub(super) fn map_u16(entries: &BTreeMap<u16, u64>) -> Vec<u8> {
    entries.iter().flat_map(|(k, v)| k.to_le_bytes().into_iter().chain(v.to_le_bytes())).collect()
}

/// An MCAP `Map<string, string>` body: each key and value length-prefixed.
pub(super) fn string_map(entries: &[(String, String)]) -> Vec<u8> {
    let mut out = Vec::new();
    for (k, v) in entries {
        for s in [k, v] {
            out.extend_from_slice(&(s.len() as u32).to_le_bytes());
            out.extend_from_slice(s.as_bytes());
        }
    }
    out
}
