//! rosbag2 bags (issue 4): a directory with one MCAP file (`ros2` profile, `ros2msg` schemas
//! with their dependencies, `cdr` messages) and a `metadata.yaml` version 8 with every field
//! rosbag2 requires (`shared/ROS2_INTEROP.md` §5).

pub mod integrity;
mod mcap_file;
mod mcap_records;
pub(crate) mod offline;
pub mod qos;
pub(crate) mod read;
pub(crate) mod repair;
pub(crate) mod seat_record;
pub(crate) mod seat_script;
mod stream;

pub use offline::{write_runs, SimClock};
pub use read::{
    messages_of, read_bag, read_file, read_messages, BagContents, ChannelInfo, FileMessages, RawMessage, RecordedBag,
};
pub use repair::{repair, RepairReport};
pub use seat_record::seat_trials;
pub use seat_script::SeatScript;

use mcap_file::McapFile;
pub use mcap_file::{Compression, Layout};
pub use qos::RosDistro;

use crate::interface::schema::MessageSchema;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// A bag could not be written.
#[derive(Debug, Error)]
pub enum BagError {
    /// File system.
    #[error("{path}: {message}")]
    Io {
        /// File or directory.
        path: PathBuf,
        /// What failed.
        message: String,
    },
    /// MCAP or CDR encoding.
    #[error("bag encoding: {0}")]
    Encode(String),
    /// The file is not an MCAP file, or its bytes are damaged.
    #[error("{path}: {damage}")]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// What is wrong, and where.
        damage: integrity::Damage,
    },
    /// The messages contradict each other (a step out of order, a second outcome).
    #[error("{path}: {message}")]
    Impossible {
        /// The file.
        path: PathBuf,
        /// Which message, and what is wrong with it.
        message: String,
    },
}

/// The MCAP header's library field.
pub const LIBRARY: &str = concat!("interactive_inference ", env!("CARGO_PKG_VERSION"));

/// How a bag is written: the MCAP layout and the rosbag2 release it is for (decision 0023).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BagOptions {
    /// Chunked (rosbag2's default, indexed) or not, and the chunks' compression.
    pub layout: Layout,
    /// Humble's or Jazzy's metadata and QoS encoding.
    pub distro: RosDistro,
}

impl Default for BagOptions {
    fn default() -> Self {
        Self { layout: Layout::Chunked(Compression::None), distro: RosDistro::Jazzy }
    }
}

/// Memory held between checkpoints before one is forced (bounds `simulate --bag`'s memory).
const AUTO_CHECKPOINT_BYTES: usize = 4 << 20;

struct Channel {
    id: u16,
    type_name: String,
    /// RIHS01 of the type, empty when its schema does not parse.
    type_hash: String,
    count: u64,
}

/// Writes a bag directory as messages come.
pub struct BagWriter {
    dir: PathBuf,
    /// The MCAP file's name as the metadata lists it.
    file: String,
    /// The names written to (the same as `file` and `metadata.yaml`, or temporary ones a repair
    /// renames into place).
    names: BagNames,
    writer: McapFile,
    schemas: BTreeMap<String, u16>,
    channels: BTreeMap<String, Channel>,
    sequence: u32,
    first: Option<u64>,
    last: u64,
    custom_data: BTreeMap<String, String>,
    distro: RosDistro,
}

/// The files a [`BagWriter`] writes in its directory.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BagNames {
    /// The MCAP file's name as `metadata.yaml` lists it.
    pub listed: String,
    /// The MCAP file written.
    pub data: String,
    /// The metadata file written.
    pub metadata: String,
}

impl Default for BagNames {
    fn default() -> Self {
        Self { listed: "bag_0.mcap".into(), data: "bag_0.mcap".into(), metadata: "metadata.yaml".into() }
    }
}

impl BagWriter {
    /// Creates `dir` (which must not hold a bag yet) with `bag_0.mcap`, as [`BagOptions`]'s
    /// default.
    pub fn create(dir: &Path, custom_data: BTreeMap<String, String>) -> Result<Self, BagError> {
        Self::create_with(dir, custom_data, BagOptions::default())
    }

    /// [`Self::create`] with `options`.
    pub fn create_with(
        dir: &Path,
        custom_data: BTreeMap<String, String>,
        options: BagOptions,
    ) -> Result<Self, BagError> {
        if dir.join("metadata.yaml").exists() {
            let e =
                BagError::Io { path: dir.to_path_buf(), message: "already holds a bag (metadata.yaml exists)".into() };
            return Err(e);
        }
        Self::create_at(dir, BagNames::default(), custom_data, options)
    }

    /// Creates a bag in `dir` under `names`; an existing file of those names is never
    /// overwritten (an error names it).
    pub fn create_at(
        dir: &Path,
        names: BagNames,
        custom_data: BTreeMap<String, String>,
        options: BagOptions,
    ) -> Result<Self, BagError> {
        let io =
            |path: &Path, e: &dyn std::fmt::Display| BagError::Io { path: path.to_path_buf(), message: e.to_string() };
        std::fs::create_dir_all(dir).map_err(|e| io(dir, &e))?;
        let path = dir.join(&names.data);
        let f = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create_new(true)
            .open(&path)
            .map_err(|e| io(&path, &e))?;
        let writer = McapFile::create(f, "ros2", LIBRARY, options.layout).map_err(|e| io(&path, &e))?;
        Ok(Self {
            dir: dir.to_path_buf(),
            file: names.listed.clone(),
            names,
            writer,
            schemas: BTreeMap::new(),
            channels: BTreeMap::new(),
            sequence: 0,
            first: None,
            last: 0,
            custom_data,
            distro: options.distro,
        })
    }

    /// Appends `msg` on `topic` at `t_ns` (log and publish time).
    pub fn write<T: MessageSchema>(&mut self, topic: &str, t_ns: u64, msg: &T) -> Result<(), BagError> {
        let data = crate::interface::encode(msg).map_err(|e| BagError::Encode(e.to_string()))?;
        self.append(topic, || (T::ros_type(), T::schema()), t_ns, &data)
    }

    /// Appends CDR bytes on `topic` of type `type_name` (with its `ros2msg` schema text).
    pub fn write_serialized(
        &mut self,
        topic: &str,
        (type_name, schema): (&str, &str),
        t_ns: u64,
        data: &[u8],
    ) -> Result<(), BagError> {
        self.append(topic, || (type_name.to_string(), schema.to_string()), t_ns, data)
    }

    /// `describe` (type name and schema) is called only for a topic not seen yet.
    fn append(
        &mut self,
        topic: &str,
        describe: impl FnOnce() -> (String, String),
        t_ns: u64,
        data: &[u8],
    ) -> Result<(), BagError> {
        if !self.channels.contains_key(topic) {
            let (type_name, schema) = describe();
            let schema_id = match self.schemas.get(&type_name) {
                Some(&id) => id,
                None => {
                    let id =
                        self.writer.add_schema(&type_name, "ros2msg", schema.as_bytes()).map_err(|e| self.io(&e))?;
                    self.schemas.insert(type_name.clone(), id);
                    id
                }
            };
            // rosbag2's channel metadata: the offered QoS, so a player offers it again, and the
            // type hash (empty, as rosbag2 leaves it, for a schema that does not parse).
            // Humble's rosbag2 knows no type hashes.
            let qos = qos::offered_yaml(topic, self.distro);
            let type_hash = crate::interface::type_hash::rihs01_of(&type_name, &schema).unwrap_or_default();
            let mut metadata = Vec::new();
            if !qos.is_empty() {
                metadata.push(("offered_qos_profiles".to_string(), qos));
            }
            if self.distro == RosDistro::Jazzy {
                metadata.push(("topic_type_hash".to_string(), type_hash.clone()));
            }
            let id = self.writer.add_channel_with(schema_id, topic, "cdr", metadata).map_err(|e| self.io(&e))?;
            self.channels.insert(topic.to_string(), Channel { id, type_name, type_hash, count: 0 });
        }
        let Some(channel) = self.channels.get_mut(topic) else {
            return Err(BagError::Encode(format!("channel {topic} missing")));
        };
        channel.count += 1;
        self.sequence += 1;
        let id = channel.id;
        self.writer.write_message(id, self.sequence, t_ns, t_ns, data).map_err(|e| self.io(&e))?;
        self.first.get_or_insert(t_ns);
        self.last = self.last.max(t_ns);
        if self.writer.pending_bytes() > AUTO_CHECKPOINT_BYTES {
            self.checkpoint()?;
        }
        Ok(())
    }

    /// An I/O error of the MCAP file.
    fn io(&self, e: &dyn std::fmt::Display) -> BagError {
        BagError::Io { path: self.dir.join(&self.names.data), message: e.to_string() }
    }

    /// Bytes written since the last checkpoint (held in memory until then).
    pub fn pending_bytes(&self) -> usize {
        self.writer.pending_bytes()
    }

    /// Puts everything written so far on disk as a complete MCAP (summary and footer
    /// included) and rewrites `metadata.yaml` with the counts so far. A process killed after
    /// this leaves a bag that every reader opens, holding every message up to here.
    pub fn checkpoint(&mut self) -> Result<(), BagError> {
        let path = self.dir.join(&self.names.data);
        self.writer.checkpoint().map_err(|e| BagError::Io { path, message: e.to_string() })?;
        self.write_metadata()
    }

    /// The `rosbag2` metadata record (what `metadata.yaml` holds, as rosbag2 writes it into
    /// the MCAP file when a bag closes), then the last checkpoint, synced to the device.
    pub fn finish(mut self) -> Result<PathBuf, BagError> {
        let info = serde_yaml::to_string(&self.info()).map_err(|e| BagError::Encode(e.to_string()))?;
        self.writer.write_metadata("rosbag2", &[("serialized_metadata".to_string(), info)]).map_err(|e| self.io(&e))?;
        self.checkpoint()?;
        let path = self.dir.join(&self.names.data);
        self.writer.sync().map_err(|e| BagError::Io { path, message: e.to_string() })?;
        Ok(self.dir.clone())
    }

    fn info(&self) -> Info {
        let start = self.first.unwrap_or(0);
        let duration = self.last.saturating_sub(start);
        let count: u64 = self.channels.values().map(|c| c.count).sum();
        let jazzy = self.distro == RosDistro::Jazzy;
        Info {
            version: if jazzy { 9 } else { 5 },
            storage_identifier: "mcap".into(),
            duration: Nanoseconds { nanoseconds: duration },
            starting_time: SinceEpoch { nanoseconds_since_epoch: start },
            message_count: count,
            topics_with_message_count: self
                .channels
                .iter()
                .map(|(name, c)| TopicCount {
                    topic_metadata: TopicMetadata {
                        name: name.clone(),
                        r#type: c.type_name.clone(),
                        serialization_format: "cdr".into(),
                        offered_qos_profiles: if jazzy {
                            OfferedQos::Profiles(qos::offered(name))
                        } else {
                            OfferedQos::Text(qos::offered_yaml(name, RosDistro::Humble))
                        },
                        type_description_hash: jazzy.then(|| c.type_hash.clone()),
                    },
                    message_count: c.count,
                })
                .collect(),
            compression_format: String::new(),
            compression_mode: String::new(),
            relative_file_paths: vec![self.file.clone()],
            files: vec![FileInfo {
                path: self.file.clone(),
                starting_time: SinceEpoch { nanoseconds_since_epoch: start },
                duration: Nanoseconds { nanoseconds: duration },
                message_count: count,
            }],
            custom_data: self.custom_data.clone(),
            ros_distro: self.distro.name().into(),
        }
    }

    fn write_metadata(&self) -> Result<(), BagError> {
        let meta = Metadata { rosbag2_bagfile_information: self.info() };
        let text = serde_yaml::to_string(&meta).map_err(|e| BagError::Encode(e.to_string()))?;
        let path = self.dir.join(&self.names.metadata);
        // Write aside and rename, so that a kill never leaves half a metadata.yaml.
        let tmp = self.dir.join(format!(".{}.tmp", self.names.metadata));
        std::fs::write(&tmp, text).map_err(|e| BagError::Io { path: tmp.clone(), message: e.to_string() })?;
        std::fs::rename(&tmp, &path).map_err(|e| BagError::Io { path: path.clone(), message: e.to_string() })?;
        Ok(())
    }
}

#[derive(Serialize)]
struct Metadata {
    rosbag2_bagfile_information: Info,
}

#[derive(Serialize)]
struct Info {
    version: u32,
    storage_identifier: String,
    duration: Nanoseconds,
    starting_time: SinceEpoch,
    message_count: u64,
    topics_with_message_count: Vec<TopicCount>,
    compression_format: String,
    compression_mode: String,
    relative_file_paths: Vec<String>,
    files: Vec<FileInfo>,
    custom_data: BTreeMap<String, String>,
    ros_distro: String,
}

#[derive(Serialize)]
struct Nanoseconds {
    nanoseconds: u64,
}

#[derive(Serialize)]
struct SinceEpoch {
    nanoseconds_since_epoch: u64,
}

#[derive(Serialize)]
struct TopicCount {
    topic_metadata: TopicMetadata,
    message_count: u64,
}

#[derive(Serialize)]
struct TopicMetadata {
    name: String,
    r#type: String,
    serialization_format: String,
    offered_qos_profiles: OfferedQos,
    #[serde(skip_serializing_if = "Option::is_none")]
    type_description_hash: Option<String>,
}

/// Jazzy's list of profiles, or the YAML text older rosbag2 releases keep there.
#[derive(Serialize)]
#[serde(untagged)]
enum OfferedQos {
    Profiles(Vec<qos::QosProfile>),
    Text(String),
}

#[derive(Serialize)]
struct FileInfo {
    path: String,
    starting_time: SinceEpoch,
    duration: Nanoseconds,
    message_count: u64,
}
