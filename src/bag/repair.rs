//! `repair BAG`: turns a bag whose MCAP file lost its summary or footer (a writer killed in the
//! middle of a write, a copy cut short), or whose `metadata.yaml` lags its file, into a complete
//! bag again. Every complete record is kept; the originals stay beside it as `*.broken`, so
//! nothing is lost (like `ros2 bag reindex` / `mcap recover`).

use super::{BagError, BagWriter};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// What a repair did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RepairReport {
    /// The file was complete and the metadata counted all its messages: nothing changed.
    AlreadyComplete {
        /// Messages in the bag.
        messages: u64,
    },
    /// A new file and metadata were written.
    Repaired {
        /// Messages kept.
        messages: u64,
        /// The file ended in an incomplete record (dropped).
        truncated: bool,
        /// Where the original file and metadata were kept.
        originals: Vec<PathBuf>,
    },
}

fn io(path: &Path, e: &dyn std::fmt::Display) -> BagError {
    BagError::Io { path: path.to_path_buf(), message: e.to_string() }
}

/// Repairs the single-file bag in `dir`; see the module doc.
pub fn repair(dir: &Path) -> Result<RepairReport, BagError> {
    let (meta_path, meta) = super::read::load_metadata(dir)?;
    let info = &meta["rosbag2_bagfile_information"];
    let files = super::read::relative_files(info);
    let [file] = files.as_slice() else {
        return Err(io(
            &meta_path,
            &format!("relative_file_paths lists {} files; repair handles single-file bags", files.len()),
        ));
    };
    let path = dir.join(file);
    let bytes = std::fs::read(&path).map_err(|e| io(&path, &e))?;
    let complete = matches!(mcap::Summary::read(&bytes), Ok(Some(_)));
    let (kept, truncated) = super::read::messages_of(&bytes, &path)?;
    drop(bytes);
    if let Some(c) =
        kept.iter().map(|m| &m.channel).find(|c| c.schema_encoding != "ros2msg" || c.message_encoding != "cdr")
    {
        return Err(io(
            &path,
            &format!(
                "channel {}: {:?}/{:?} is not a ros2msg/cdr channel",
                c.topic, c.schema_encoding, c.message_encoding
            ),
        ));
    }
    let counted = info["message_count"].as_u64();
    if complete && !truncated && counted == Some(kept.len() as u64) {
        return Ok(RepairReport::AlreadyComplete { messages: kept.len() as u64 });
    }
    let custom: BTreeMap<String, String> = info["custom_data"]
        .as_mapping()
        .map(|m| m.iter().filter_map(|(k, v)| Some((k.as_str()?.to_string(), v.as_str()?.to_string()))).collect())
        .unwrap_or_default();
    let mut originals = Vec::new();
    for from in [&path, &meta_path] {
        let to = PathBuf::from(format!("{}.broken", from.display()));
        if to.exists() {
            return Err(io(&to, &"exists already (an earlier repair?): move it away first"));
        }
        std::fs::rename(from, &to).map_err(|e| io(from, &e))?;
        originals.push(to);
    }
    let mut bag = BagWriter::create(dir, custom)?;
    for m in &kept {
        bag.write_serialized(m.topic(), (&m.channel.type_name, &m.channel.schema), m.log_time, &m.data)?;
    }
    bag.finish()?;
    Ok(RepairReport::Repaired { messages: kept.len() as u64, truncated, originals })
}
