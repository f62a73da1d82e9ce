//! Integrity of an MCAP file before anything reads its messages (issue 9): the magic, every
//! record's length (a record may not claim more bytes than the file holds), each chunk's
//! framing (its header, and the records of an uncompressed chunk within it), the data-section
//! CRC of the data end record and the summary CRC of the footer. Chunk CRCs are checked by the
//! reader as it opens each chunk (`bag::stream`). Pure: bytes in, findings out.

/// The leading and trailing magic of an MCAP file.
pub const MAGIC: &[u8; 8] = b"\x89MCAP0\r\n";

const DATA_END: u8 = 0x0F;
const CHUNK: u8 = 0x06;
const FOOTER: u8 = 0x02;
/// Opcode, length, and the footer's summary start, summary-offset start and CRC.
const FOOTER_LEN: usize = 1 + 8 + 8 + 8 + 4;

/// What the check found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Findings {
    /// The first record that does not fit in the file, if any: its byte offset (a writer killed
    /// mid-write, or a file cut short). Everything before it is readable.
    pub truncated_at: Option<u64>,
    /// Whether the file ends with a footer and the trailing magic (a finished or checkpointed
    /// file does).
    pub has_footer: bool,
}

/// Damage that makes a file unusable as it is.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum Damage {
    /// Not an MCAP file at all.
    #[error("not an MCAP file: {0}")]
    NotMcap(String),
    /// A stored CRC does not match the bytes it covers.
    #[error("{what} CRC mismatch: stored {stored:#010x}, computed {computed:#010x} over bytes {from}..{to}")]
    Crc {
        /// Which CRC.
        what: &'static str,
        /// As stored in the file.
        stored: u32,
        /// As computed from the bytes.
        computed: u32,
        /// First byte covered.
        from: u64,
        /// Byte after the last one covered.
        to: u64,
    },
    /// A record's inner framing contradicts itself (the record fits in the file).
    #[error("{what} at byte {at}: {problem}")]
    Framing {
        /// Which record.
        what: &'static str,
        /// Its byte offset.
        at: u64,
        /// What does not fit.
        problem: String,
    },
}

fn u64_at(bytes: &[u8], at: usize) -> Option<u64> {
    bytes.get(at..at + 8).and_then(|b| b.try_into().ok()).map(u64::from_le_bytes)
}

fn u32_at(bytes: &[u8], at: usize) -> Option<u32> {
    bytes.get(at..at + 4).and_then(|b| b.try_into().ok()).map(u32::from_le_bytes)
}

/// Checks `bytes` as an MCAP file; a CRC mismatch or a wrong magic is [`Damage`].
pub fn check(bytes: &[u8]) -> Result<Findings, Damage> {
    if bytes.len() < MAGIC.len() || &bytes[..MAGIC.len()] != MAGIC {
        let what = if bytes.is_empty() {
            "empty".to_string()
        } else {
            format!("{} bytes without the MCAP magic", bytes.len())
        };
        return Err(Damage::NotMcap(what));
    }
    let mut at = MAGIC.len();
    let mut truncated_at = None;
    let mut data_end = None;
    while at < bytes.len() {
        let (Some(&opcode), Some(length)) = (bytes.get(at), u64_at(bytes, at + 1)) else {
            truncated_at = Some(at as u64);
            break;
        };
        let end = (at as u64).checked_add(9).and_then(|e| e.checked_add(length)).filter(|&e| e <= bytes.len() as u64);
        let Some(end) = end else {
            truncated_at = Some(at as u64);
            break;
        };
        if opcode == DATA_END {
            data_end = Some((at, u32_at(bytes, at + 9)));
            break;
        }
        if opcode == CHUNK {
            chunk_framing(&bytes[at + 9..end as usize], at as u64)?;
        }
        at = end as usize;
    }
    if let Some((at, Some(stored))) = data_end {
        let computed = crc32fast::hash(&bytes[..at]);
        if stored != 0 && stored != computed {
            return Err(Damage::Crc { what: "data section", stored, computed, from: 0, to: at as u64 });
        }
    }
    let has_footer = truncated_at.is_none() && data_end.is_some() && footer_checks(bytes)?;
    Ok(Findings { truncated_at, has_footer })
}

/// The complete records at the start of a chunk that the file's end cuts off (`at`: where
/// the chunk record starts): for an uncompressed chunk its bytes up to the cut, for a zstd or
/// lz4 one what decompresses from them (whole blocks: up to 128 KiB for zstd, 64 KiB for lz4
/// frames as written here); `None` when
/// `at` holds no chunk header. The chunk's CRC covers
/// the whole chunk, so these records are only checked for framing.
pub(super) fn cut_chunk_records(bytes: &[u8], at: usize) -> Option<Vec<u8>> {
    if bytes.get(at) != Some(&CHUNK) {
        return None;
    }
    let body = bytes.get(at + 9..)?;
    let name_len = u32_at(body, 28)? as usize;
    let name = body.get(32..32 + name_len)?;
    let records = body.get(32 + name_len + 8..)?;
    let plain = match name {
        b"" => records.to_vec(),
        b"zstd" => {
            let mut out = Vec::new();
            let mut decoder = zstd::stream::read::Decoder::new(records).ok()?;
            // Reads until the cut ends the frame; what came out before is kept.
            let _ = std::io::Read::read_to_end(&mut decoder, &mut out);
            out
        }
        b"lz4" => {
            let mut out = Vec::new();
            let mut decoder = lz4::Decoder::new(records).ok()?;
            // The same for an LZ4 frame: whole blocks (64 KiB by default) come back.
            let _ = std::io::Read::read_to_end(&mut decoder, &mut out);
            out
        }
        _ => return None,
    };
    let mut end = 0usize;
    while let Some(length) = u64_at(&plain, end + 1) {
        match (end as u64).checked_add(9).and_then(|e| e.checked_add(length)).filter(|&e| e <= plain.len() as u64) {
            Some(next) => end = next as usize,
            None => break,
        }
    }
    Some(plain[..end].to_vec())
}

/// A chunk's header fits its record, its records section fits the rest, and the records of an
/// uncompressed chunk tile that section exactly. (mcap 0.26 subtracts an inner record's length
/// from what is left of the chunk unchecked: it overflows on a record that claims too much,
/// found by the `mcap` fuzz target.) A compressed chunk's records are checked by its CRC.
fn chunk_framing(body: &[u8], at: u64) -> Result<(), Damage> {
    let bad = |problem: String| Damage::Framing { what: "chunk", at, problem };
    // Start and end time, uncompressed size and CRC, then the compression name.
    let name_len = u32_at(body, 28).ok_or_else(|| bad(format!("a {}-byte record has no header", body.len())))?;
    let name_end = 32usize.checked_add(name_len as usize).filter(|&e| e <= body.len());
    let name_end = name_end.ok_or_else(|| bad(format!("compression name of {name_len} bytes")))?;
    let size = u64_at(body, name_end).ok_or_else(|| bad("no records size".into()))?;
    let records = &body[name_end + 8..];
    if size > records.len() as u64 {
        return Err(bad(format!("records of {size} bytes in {} left", records.len())));
    }
    if name_len > 0 {
        return Ok(());
    }
    let records = &records[..size as usize];
    let mut pos = 0usize;
    while pos < records.len() {
        let left = records.len() - pos;
        match u64_at(records, pos + 1) {
            Some(length) if length <= (left - 9) as u64 => pos += 9 + length as usize,
            _ => return Err(bad(format!("inner record at offset {pos} does not fit the {left} bytes left"))),
        }
    }
    Ok(())
}

/// Checks the footer's summary CRC; false when there is no footer.
fn footer_checks(bytes: &[u8]) -> Result<bool, Damage> {
    let n = bytes.len();
    if n < MAGIC.len() + FOOTER_LEN || &bytes[n - MAGIC.len()..] != MAGIC {
        return Ok(false);
    }
    let footer = n - MAGIC.len() - FOOTER_LEN;
    if bytes[footer] != FOOTER || u64_at(bytes, footer + 1) != Some(20) {
        return Ok(false);
    }
    let summary_start = u64_at(bytes, footer + 9).unwrap_or(0) as usize;
    let Some(stored) = u32_at(bytes, footer + FOOTER_LEN - 4) else { return Ok(false) };
    let from = if summary_start == 0 || summary_start > footer { footer } else { summary_start };
    let computed = crc32fast::hash(&bytes[from..footer + FOOTER_LEN - 4]);
    if stored != 0 && stored != computed {
        let to = (footer + FOOTER_LEN - 4) as u64;
        return Err(Damage::Crc { what: "summary", stored, computed, from: from as u64, to });
    }
    Ok(true)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small complete bag written by our writer.
    fn bag_bytes() -> Vec<u8> {
        let dir = std::env::temp_dir().join(format!("ii-integrity-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let mut bag = crate::bag::BagWriter::create(&dir, Default::default()).unwrap();
        for i in 0..20u64 {
            bag.write("/world/parameters", i, &crate::interface::StdString { data: format!("x{i}") }).unwrap();
        }
        bag.finish().unwrap();
        std::fs::read(dir.join("bag_0.mcap")).unwrap()
    }

    #[test]
    fn a_complete_file_passes_and_every_flipped_bit_or_cut_is_found() {
        let bytes = bag_bytes();
        assert_eq!(check(&bytes), Ok(Findings { truncated_at: None, has_footer: true }));
        // Flip one bit in every byte after the magic: each is a CRC mismatch, a record that no
        // longer fits (truncated) or a broken footer, never accepted as a complete, intact
        // file. The one exception is the data end record's length, which no CRC covers and no
        // reader needs (the summary is found from the footer).
        let data_end = (MAGIC.len()..bytes.len()).find(|&i| bytes[i] == DATA_END && u64_at(&bytes, i + 1) == Some(4));
        let harmless = data_end.map_or(0..0, |at| at + 1..at + 9);
        for i in (MAGIC.len()..bytes.len() - MAGIC.len()).filter(|i| !harmless.contains(i)) {
            let mut b = bytes.clone();
            b[i] ^= 0x10;
            let ok = matches!(check(&b), Ok(Findings { truncated_at: None, has_footer: true }));
            assert!(!ok, "a flipped bit at byte {i} of {} went unnoticed", bytes.len());
        }
        for cut in [MAGIC.len() + 3, bytes.len() / 2, bytes.len() - 1] {
            let f = check(&bytes[..cut]).unwrap();
            assert!(f.truncated_at.is_some() || !f.has_footer, "cut at {cut}: {f:?}");
        }
        assert!(matches!(check(b""), Err(Damage::NotMcap(_))));
        assert!(matches!(check(b"\x89MCAP0\r"), Err(Damage::NotMcap(_))));
        assert!(matches!(check(b"junk junk junk"), Err(Damage::NotMcap(_))));
        // A record claiming more bytes than there are is a truncation, not an allocation.
        let mut huge = bytes[..MAGIC.len()].to_vec();
        huge.extend_from_slice(&[0x01]);
        huge.extend_from_slice(&u64::MAX.to_le_bytes());
        assert_eq!(check(&huge).unwrap().truncated_at, Some(8));
    }

    /// A file of the magic and one uncompressed chunk whose one inner record claims `claimed`
    /// bytes and has 3.
    fn one_chunk(claimed: u64) -> Vec<u8> {
        let mut inner = vec![0x05];
        inner.extend_from_slice(&claimed.to_le_bytes());
        inner.extend_from_slice(&[1, 2, 3]);
        let mut body = vec![0; 28];
        body.extend_from_slice(&0u32.to_le_bytes());
        body.extend_from_slice(&(inner.len() as u64).to_le_bytes());
        body.extend_from_slice(&inner);
        let mut file = MAGIC.to_vec();
        file.push(CHUNK);
        file.extend_from_slice(&(body.len() as u64).to_le_bytes());
        file.extend_from_slice(&body);
        file
    }

    #[test]
    fn a_chunk_whose_records_do_not_fit_it_is_damage_with_its_offset() {
        assert_eq!(check(&one_chunk(3)).map(|f| f.truncated_at), Ok(None));
        for claimed in [4, 1 << 40, u64::MAX] {
            let damage = check(&one_chunk(claimed)).unwrap_err();
            assert!(matches!(damage, Damage::Framing { what: "chunk", at: 8, .. }), "{damage}");
        }
        let mut short = one_chunk(3);
        short.truncate(MAGIC.len() + 9);
        short[MAGIC.len() + 1..].copy_from_slice(&0u64.to_le_bytes());
        assert!(matches!(check(&short), Err(Damage::Framing { .. })));
    }

    #[test]
    fn a_file_cut_inside_a_chunk_keeps_the_chunks_complete_records() {
        use crate::bag::{BagOptions, BagWriter, Compression, Layout};
        for compression in [Compression::None, Compression::Zstd, Compression::Lz4] {
            let dir = std::env::temp_dir().join(format!("ii-cut-chunk-{compression:?}-{}", std::process::id()));
            let _ = std::fs::remove_dir_all(&dir);
            let options = BagOptions { layout: Layout::Chunked(compression), ..BagOptions::default() };
            let mut bag = BagWriter::create_with(&dir, Default::default(), options).unwrap();
            // 4000 messages: over zstd's 128 KiB block, the unit a cut zstd frame gives back.
            for i in 0..4000u64 {
                // Varied bytes, so that zstd has something to do.
                let data: Vec<u8> = (0..64).map(|k| ((i * 31 + k * 7) % 251) as u8).collect();
                bag.write_serialized("/chatter", ("std_msgs/msg/String", "string data\n"), 1_000 + i, &data).unwrap();
            }
            bag.finish().unwrap();
            let file = dir.join("bag_0.mcap");
            let bytes = std::fs::read(&file).unwrap();
            // One chunk holds everything: cut it in its middle.
            let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
            let [chunk] = summary.chunk_indexes.as_slice() else { panic!("one chunk") };
            let cut = &bytes[..(chunk.chunk_start_offset + chunk.chunk_length / 2) as usize];
            let read = crate::bag::messages_of(cut, &file).unwrap();
            assert!(read.truncated_at.is_some(), "{compression:?}");
            let n = read.messages.len();
            assert!((1..4000).contains(&n), "{compression:?}: {n} of 4000 messages from half a chunk");
            for (i, m) in read.messages.iter().enumerate() {
                assert_eq!(m.log_time, 1_000 + i as u64, "{compression:?}: in order, none altered");
            }
            std::fs::remove_dir_all(&dir).unwrap();
        }
    }
}
