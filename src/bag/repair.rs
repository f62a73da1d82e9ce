//! `repair BAG`: turns a bag whose MCAP file lost its summary or footer (a writer killed in the
//! middle of a write, a copy cut short), or whose `metadata.yaml` lags its file, into a complete
//! bag again. Every complete record is kept; the originals stay beside it as `*.broken`, so
//! nothing is lost (like `ros2 bag reindex` / `mcap recover`).

use super::{BagError, BagNames, BagWriter};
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

/// What the bag's metadata says, if it has any.
struct Listed {
    file: String,
    counted: Option<u64>,
    custom: BTreeMap<String, String>,
    distro: super::RosDistro,
}

/// The bag's metadata, or (when `metadata.yaml` is missing) the single MCAP file of `dir`.
fn listed(dir: &Path) -> Result<Option<Listed>, BagError> {
    let meta_path = dir.join("metadata.yaml");
    if !meta_path.exists() {
        return Ok(None);
    }
    let (_, meta) = super::read::load_metadata(dir)?;
    let info = &meta["rosbag2_bagfile_information"];
    let files = super::read::relative_files(info);
    let [file] = files.as_slice() else {
        let why = format!("relative_file_paths lists {} files; repair handles single-file bags", files.len());
        return Err(io(&meta_path, &why));
    };
    let custom = info["custom_data"]
        .as_mapping()
        .map(|m| m.iter().filter_map(|(k, v)| Some((k.as_str()?.to_string(), v.as_str()?.to_string()))).collect())
        .unwrap_or_default();
    // Metadata version 5 is what Humble's rosbag2 reads (and what `ros_distro: humble` writes).
    let distro = if info["version"].as_u64() == Some(5) { super::RosDistro::Humble } else { super::RosDistro::Jazzy };
    Ok(Some(Listed { file: file.clone(), counted: info["message_count"].as_u64(), custom, distro }))
}

/// The one `.mcap` file of a directory without metadata.
fn lone_mcap(dir: &Path) -> Result<String, BagError> {
    let entries = std::fs::read_dir(dir).map_err(|e| io(dir, &e))?;
    let names: Vec<String> = entries
        .flatten()
        .filter(|e| e.path().is_file())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".mcap"))
        .collect();
    match names.as_slice() {
        [one] => Ok(one.clone()),
        _ => Err(io(
            dir,
            &format!("no metadata.yaml and {} .mcap files: which one is the bag cannot be known", names.len()),
        )),
    }
}

/// Repairs the single-file bag in `dir`; see the module doc. It reads only inside `dir`, never
/// overwrites a file it did not create, and replaces a file only by renaming a complete new one
/// over it after keeping the original as `*.broken`.
pub fn repair(dir: &Path) -> Result<RepairReport, BagError> {
    let listed = listed(dir)?;
    let file = match &listed {
        Some(l) => l.file.clone(),
        None => lone_mcap(dir)?,
    };
    let path = super::read::file_in(dir, &file)?;
    let bytes = std::fs::read(&path).map_err(|e| io(&path, &e))?;
    // A file that is not MCAP, or whose CRCs fail, is refused: a rewrite would keep damage.
    let read = super::read::messages_of(&bytes, &path)?;
    drop(bytes);
    let kept = &read.messages;
    if let Some(c) =
        kept.iter().map(|m| &m.channel).find(|c| c.schema_encoding != "ros2msg" || c.message_encoding != "cdr")
    {
        let why = format!(
            "channel {}: {:?}/{:?} is not a ros2msg/cdr channel",
            c.topic, c.schema_encoding, c.message_encoding
        );
        return Err(io(&path, &why));
    }
    let truncated = read.truncated_at.is_some();
    if let Some(l) = &listed {
        if read.complete && !truncated && l.counted == Some(kept.len() as u64) {
            return Ok(RepairReport::AlreadyComplete { messages: kept.len() as u64 });
        }
    }
    let custom = match listed.as_ref() {
        Some(l) => l.custom.clone(),
        None => rebuilt_custom_data(kept, &file)?,
    };
    let distro = listed.as_ref().map_or(super::RosDistro::Jazzy, |l| l.distro);
    let names = BagNames {
        listed: file.clone(),
        data: format!("{file}.repairing"),
        metadata: "metadata.yaml.repairing".into(),
    };
    let renames =
        [(path.clone(), Some(dir.join(&names.data))), (dir.join("metadata.yaml"), Some(dir.join(&names.metadata)))];
    for (original, _) in &renames {
        let kept_as = broken(original);
        if kept_as.exists() {
            return Err(io(&kept_as, &"exists already (an earlier repair?): move it away first"));
        }
    }
    let options = super::BagOptions { distro, ..super::BagOptions::default() };
    let mut bag = BagWriter::create_at(dir, names, custom, options)?;
    for m in kept {
        bag.write_serialized(m.topic(), (&m.channel.type_name, &m.channel.schema), m.log_time, &m.data)?;
    }
    bag.finish()?;
    let mut originals = Vec::new();
    for (original, new) in renames {
        if original.exists() {
            let kept_as = broken(&original);
            std::fs::rename(&original, &kept_as).map_err(|e| io(&original, &e))?;
            originals.push(kept_as);
        }
        if let Some(new) = new {
            std::fs::rename(&new, &original).map_err(|e| io(&new, &e))?;
        }
    }
    Ok(RepairReport::Repaired { messages: kept.len() as u64, truncated, originals })
}

/// Where an original is kept.
fn broken(path: &Path) -> PathBuf {
    PathBuf::from(format!("{}.broken", path.display()))
}

/// The `custom_data` of a bag whose metadata was lost: its experiment, from the recorded
/// `world/parameters`, when there is one.
fn rebuilt_custom_data(kept: &[super::read::RawMessage], file: &str) -> Result<BTreeMap<String, String>, BagError> {
    let mut custom = BTreeMap::new();
    custom.insert("source".to_string(), format!("metadata.yaml rebuilt by repair from {file}"));
    if let Some(raw) = super::read::config_from_parameters(kept).transpose()? {
        custom.insert("config".to_string(), serde_yaml::to_string(&raw).map_err(|e| BagError::Encode(e.to_string()))?);
    }
    Ok(custom)
}
