//! The messages of an MCAP file in file order, through the mcap crate's sans-io reader.
//!
//! Only schema, channel and message records are parsed; every other record (attachments,
//! metadata, indexes) is skipped unparsed. Why: mcap 0.26's attachment parser slices
//! `body[header_len..body.len() - 4]` and panics on a short attachment record (found by
//! `fuzz/` target `mcap`, reproducer kept in `fuzz/regressions/mcap/`), and a bag reader needs
//! nothing from those records. The data end and footer records are read (and their CRCs
//! checked) by the reader itself. Chunks are opened (and their CRCs checked) by the reader, so the
//! records inside them take the same path.

use mcap::records::{op, Record};
use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};
use mcap::McapError;

/// The largest record read, in bytes: far above any message of ours (kilobytes) or a camera
/// frame, and a bound on what a corrupt length inside a compressed chunk can make the reader
/// allocate (without one, mcap 0.26 reserves whatever the length says: an 1.8 EB allocation,
/// found by the `mcap` fuzz target).
pub(super) const RECORD_LIMIT: usize = 256 << 20;

/// One message, linked to its channel.
pub(super) struct StreamedMessage {
    pub channel: std::sync::Arc<mcap::Channel<'static>>,
    pub log_time: u64,
    pub data: Vec<u8>,
}

/// Calls `each` with every message of `bytes` (an MCAP file from its leading magic), in file
/// order; the first malformed record, unknown channel or conflicting redefinition ends it with
/// the error. The summary's schema and channel records are checked against the data section's.
pub(super) fn for_each_message(bytes: &[u8], mut each: impl FnMut(StreamedMessage)) -> Result<(), McapError> {
    let options = LinearReaderOptions::default()
        .with_skip_end_magic(true)
        .with_validate_chunk_crcs(true)
        .with_record_length_limit(RECORD_LIMIT);
    let mut reader = LinearReader::new_with_options(options);
    let mut channels = mcap::read::ChannelAccumulator::default();
    let mut rest = bytes;
    while let Some(event) = reader.next_event() {
        match event? {
            LinearReadEvent::ReadRequest(need) => {
                let n = need.min(rest.len());
                reader.insert(n).copy_from_slice(&rest[..n]);
                reader.notify_read(n);
                rest = &rest[n..];
            }
            LinearReadEvent::Record { opcode, data } if matches!(opcode, op::SCHEMA | op::CHANNEL | op::MESSAGE) => {
                match mcap::parse_record(opcode, data)? {
                    Record::Schema { header, data } => channels.add_schema_from_slice(header, &data)?,
                    Record::Channel(channel) => channels.add_channel(channel)?,
                    Record::Message { header, data } => {
                        let channel = channels
                            .get(header.channel_id)
                            .ok_or(McapError::UnknownChannel(header.sequence, header.channel_id))?;
                        each(StreamedMessage { channel, log_time: header.log_time, data: data.into_owned() });
                    }
                    _ => {}
                }
            }
            LinearReadEvent::Record { .. } => {}
        }
    }
    Ok(())
}
