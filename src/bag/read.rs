//! Reading a bag back: its messages in recorded order (for `replay`), and the trials it holds
//! as `trials.csv` rows computed by the same metrics as `simulate` (for `analyze`).

use super::BagError;
use crate::analysis::rows::{Diagnostics, PlayedTrial};
use crate::config;
use crate::dyad::Experiment;
use crate::interface::boundary::{SeatDiagnostics, Session};
use crate::interface::std_types::StdString;
use crate::interface::topics::{Topic, TopicIndex};
use crate::interface::{decode, AgentDiagnostics, TrialOutcome, WorldState};
use crate::maze::{Cell, Seat};
use crate::protocol::{StepState, TrialEnd, TrialKey};
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

/// What `analyze` needs from a bag.
pub struct BagContents {
    /// The experiment, from `custom_data.config` of `metadata.yaml`.
    pub experiment: Experiment,
    /// `trials.csv` text.
    pub trials_csv: String,
    /// `outcomes.csv` text.
    pub outcomes_csv: String,
    /// Messages that could not be decoded or were out of range (ignored).
    pub rejected: usize,
}

fn io(path: &Path, e: &dyn std::fmt::Display) -> BagError {
    BagError::Io { path: path.to_path_buf(), message: e.to_string() }
}

/// A recorded channel: its topic and type, and the schema it was recorded with.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct ChannelInfo {
    /// Topic, as recorded (absolute).
    pub topic: String,
    /// ROS type, e.g. `interactive_inference_msgs/msg/WorldState` (empty without a schema).
    pub type_name: String,
    /// Schema encoding (`ros2msg` for ours).
    pub schema_encoding: String,
    /// Schema text (the `.msg` text and its dependencies).
    pub schema: String,
    /// Message encoding (`cdr` for ours).
    pub message_encoding: String,
}

/// One recorded message, still serialised (CDR).
#[derive(Debug, Clone)]
pub struct RawMessage {
    /// Its channel, shared by every message of the channel.
    pub channel: Arc<ChannelInfo>,
    /// Log (receive) time in ns.
    pub log_time: u64,
    /// CDR bytes with their encapsulation header.
    pub data: Vec<u8>,
}

impl RawMessage {
    /// The recorded topic.
    pub fn topic(&self) -> &str {
        &self.channel.topic
    }
}

/// Every complete message of one MCAP file in file order, and whether a record could not be
/// read (e.g. the partial tail of a killed writer; the messages before it are kept).
pub fn read_file(path: &Path) -> Result<(Vec<RawMessage>, bool), BagError> {
    let bytes = std::fs::read(path).map_err(|e| io(path, &e))?;
    messages_of(&bytes, path)
}

/// [`read_file`] of bytes already read (`path` names them in errors).
pub fn messages_of(bytes: &[u8], path: &Path) -> Result<(Vec<RawMessage>, bool), BagError> {
    let mut channels: BTreeMap<u16, Arc<ChannelInfo>> = BTreeMap::new();
    let mut messages = Vec::new();
    for message in mcap::MessageStream::new(bytes).map_err(|e| io(path, &e))? {
        let Ok(m) = message else {
            return Ok((messages, true));
        };
        let channel = channels
            .entry(m.channel.id)
            .or_insert_with(|| {
                let schema = m.channel.schema.as_deref();
                Arc::new(ChannelInfo {
                    topic: m.channel.topic.clone(),
                    type_name: schema.map(|s| s.name.clone()).unwrap_or_default(),
                    schema_encoding: schema.map(|s| s.encoding.clone()).unwrap_or_default(),
                    schema: schema.map(|s| String::from_utf8_lossy(&s.data).into_owned()).unwrap_or_default(),
                    message_encoding: m.channel.message_encoding.clone(),
                })
            })
            .clone();
        messages.push(RawMessage { channel, log_time: m.log_time, data: m.data.into_owned() });
    }
    Ok((messages, false))
}

/// A bag's experiment and messages.
pub struct RecordedBag {
    /// The experiment, from `custom_data.config` of `metadata.yaml`.
    pub experiment: Experiment,
    /// Every complete message, in file order (which is recording order).
    pub messages: Vec<RawMessage>,
    /// A record could not be read (e.g. the partial tail of a killed writer); the messages
    /// before it are kept.
    pub truncated: bool,
}

/// `DIR/metadata.yaml`: its path and parsed content.
pub(super) fn load_metadata(dir: &Path) -> Result<(std::path::PathBuf, serde_yaml::Value), BagError> {
    let path = dir.join("metadata.yaml");
    let text = std::fs::read_to_string(&path).map_err(|e| io(&path, &e))?;
    let value = serde_yaml::from_str(&text).map_err(|e| io(&path, &e))?;
    Ok((path, value))
}

/// The MCAP files a bag's `rosbag2_bagfile_information` lists.
pub(super) fn relative_files(info: &serde_yaml::Value) -> Vec<String> {
    info["relative_file_paths"]
        .as_sequence()
        .map(|v| v.iter().filter_map(|f| f.as_str().map(str::to_string)).collect())
        .unwrap_or_default()
}

/// Reads the metadata and every message of a bag directory.
pub fn read_messages(dir: &Path) -> Result<RecordedBag, BagError> {
    let (meta_path, meta) = load_metadata(dir)?;
    let info = &meta["rosbag2_bagfile_information"];
    let files = relative_files(info);
    if files.is_empty() {
        return Err(io(&meta_path, &"relative_file_paths lists no file"));
    }
    let mut messages = Vec::new();
    let mut truncated = false;
    for file in files {
        let (more, cut) = read_file(&dir.join(&file))?;
        messages.extend(more);
        truncated |= cut;
    }
    let raw = match info["custom_data"]["config"].as_str() {
        Some(text) => serde_yaml::from_str(text).map_err(|e| io(&meta_path, &format!("custom_data.config: {e}")))?,
        // A bag recorded by other tools (`ros2 bag record`) has no custom_data: the world's
        // latched parameters, if recorded, say what ran.
        None => config_from_parameters(&messages).ok_or_else(|| {
            io(
                &meta_path,
                &"no custom_data.config and no readable /world/parameters message: the experiment cannot be known",
            )
        })??,
    };
    let experiment = config::validate_file(&meta_path, &raw).map_err(|e| io(&meta_path, &e))?;
    Ok(RecordedBag { experiment, messages, truncated })
}

/// The config in the first `world/parameters` message, if any (an error if it is unreadable).
fn config_from_parameters(messages: &[RawMessage]) -> Option<Result<config::RawParams, BagError>> {
    let m = messages.iter().find(|m| Topic::from_recorded(m.topic(), &Seat::BOTH) == Some(Topic::Parameters))?;
    let bad = |e: &dyn std::fmt::Display| BagError::Encode(format!("{}: {e}", m.topic()));
    Some(
        decode::<StdString>(&m.data)
            .map_err(|e| bad(&e))
            .and_then(|p| serde_json::from_str::<serde_json::Value>(&p.data).map_err(|e| bad(&e)))
            .and_then(|v| serde_json::from_value(v["config"].clone()).map_err(|e| bad(&format!("config: {e}")))),
    )
}

/// Reads a bag directory written by `simulate --bag` (or a recorder of the same topics): the
/// trials it holds, every message checked at the wire boundary as a live one would be.
pub fn read_bag(dir: &Path) -> Result<BagContents, BagError> {
    let RecordedBag { experiment, messages, truncated } = read_messages(dir)?;
    let session = Session::of(&experiment);
    let mut diags = Diagnostics::new(&experiment);
    let mut paths: BTreeMap<TrialKey, Vec<Vec<Cell>>> = BTreeMap::new();
    let mut played = Vec::new();
    let mut rejected = usize::from(truncated);
    let mut topics = TopicIndex::new(experiment.seats());
    for m in &messages {
        let accepted = match topics.get(m.topic()) {
            Some(Topic::State) => checked::<WorldState, StepState>(m, &session).map(|s| {
                let p = paths.entry(s.key.trial).or_insert_with(|| vec![Vec::new(); s.cells.len()]);
                p.iter_mut().zip(&s.cells).for_each(|(p, &c)| p.push(c));
            }),
            Some(Topic::Outcome) => checked::<TrialOutcome, TrialEnd>(m, &session).map(|e| {
                let mut p = paths.remove(&e.key).unwrap_or_else(|| vec![Vec::new(); e.final_cells.len()]);
                p.iter_mut().zip(&e.final_cells).for_each(|(p, &c)| p.push(c));
                played.push(PlayedTrial::new(&e, p));
            }),
            Some(Topic::Diagnostics(seat)) => checked::<AgentDiagnostics, SeatDiagnostics>(m, &session)
                .and_then(|d| diags.add(seat, &d).then_some(()).ok_or(())),
            _ => Ok(()),
        };
        rejected += usize::from(accepted.is_err());
    }
    let (trials_csv, outcomes_csv) = diags.rows(&experiment, &played);
    Ok(BagContents { experiment, trials_csv, outcomes_csv, rejected })
}

/// A recorded message decoded as `W` and checked into `C`.
fn checked<W, C>(m: &RawMessage, session: &Session<'_>) -> Result<C, ()>
where
    W: serde::de::DeserializeOwned,
    for<'a> C: TryFrom<(&'a W, &'a Session<'a>)>,
{
    let wire: W = decode(&m.data).map_err(|_| ())?;
    C::try_from((&wire, session)).map_err(|_| ())
}
