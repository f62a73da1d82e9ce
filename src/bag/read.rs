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
use std::path::{Component, Path, PathBuf};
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
    /// Trials read.
    pub trials: usize,
    /// What a reader should know: a truncated file, a recording that begins mid-trial, seats
    /// that moved further than one cell.
    pub warnings: Vec<String>,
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
    /// The channel's `offered_qos_profiles` metadata as rosbag2 writes it (YAML text; empty
    /// when the channel has none).
    pub offered_qos_profiles: String,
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

/// The complete messages of one MCAP file.
#[derive(Debug, Clone, Default)]
pub struct FileMessages {
    /// In file order.
    pub messages: Vec<RawMessage>,
    /// Where the file stops making sense: the first record that does not fit (the partial tail
    /// of a killed writer, a copy cut short). The messages before it are kept.
    pub truncated_at: Option<u64>,
    /// The file ends with its summary and footer.
    pub complete: bool,
}

/// Every complete message of one MCAP file in file order, after checking its integrity
/// ([`super::integrity`]): a file that is not MCAP or whose CRCs do not match is an error.
pub fn read_file(path: &Path) -> Result<FileMessages, BagError> {
    let bytes = std::fs::read(path).map_err(|e| io(path, &e))?;
    messages_of(&bytes, path)
}

/// What a reader keeps of an MCAP channel.
fn channel_info(channel: &mcap::Channel) -> ChannelInfo {
    let schema = channel.schema.as_deref();
    ChannelInfo {
        topic: channel.topic.clone(),
        type_name: schema.map(|s| s.name.clone()).unwrap_or_default(),
        schema_encoding: schema.map(|s| s.encoding.clone()).unwrap_or_default(),
        schema: schema.map(|s| String::from_utf8_lossy(&s.data).into_owned()).unwrap_or_default(),
        message_encoding: channel.message_encoding.clone(),
        offered_qos_profiles: channel.metadata.get("offered_qos_profiles").cloned().unwrap_or_default(),
    }
}

/// [`read_file`] of bytes already read (`path` names them in errors).
pub fn messages_of(bytes: &[u8], path: &Path) -> Result<FileMessages, BagError> {
    let corrupt = |damage| BagError::Corrupt { path: path.to_path_buf(), damage };
    let findings = super::integrity::check(bytes).map_err(corrupt)?;
    // A file cut inside a chunk: the complete records of that chunk's readable part follow
    // the complete records before it, so a cut loses no more than a cut unchunked file.
    let recovered;
    let readable = match findings.truncated_at {
        None => bytes,
        Some(at) => match super::integrity::cut_chunk_records(bytes, at as usize) {
            Some(records) => {
                recovered = [&bytes[..at as usize], &records].concat();
                &recovered
            }
            None => &bytes[..at as usize],
        },
    };
    let mut out =
        FileMessages { messages: Vec::new(), truncated_at: findings.truncated_at, complete: findings.has_footer };
    let mut channels: BTreeMap<u16, Arc<ChannelInfo>> = BTreeMap::new();
    let mut messages = Vec::new();
    let streamed = super::stream::for_each_message(readable, |m| {
        let channel = channels.entry(m.channel.id).or_insert_with(|| Arc::new(channel_info(&m.channel))).clone();
        messages.push(RawMessage { channel, log_time: m.log_time, data: m.data });
    });
    out.messages = messages;
    match streamed {
        Ok(()) => {}
        Err(mcap::McapError::BadChunkCrc { saved, calculated }) => {
            let what = "chunk";
            let damage = super::integrity::Damage::Crc { what, stored: saved, computed: calculated, from: 0, to: 0 };
            return Err(corrupt(damage));
        }
        Err(_) => {
            out.truncated_at.get_or_insert(readable.len() as u64);
        }
    }
    Ok(out)
}

/// A bag's experiment and messages.
pub struct RecordedBag {
    /// The experiment, from `custom_data.config` of `metadata.yaml` or the recorded
    /// `/world/parameters`; for another tool's bag, why it cannot be known.
    pub experiment: Result<Experiment, BagError>,
    /// Every complete message, in file order (which is recording order).
    pub messages: Vec<RawMessage>,
    /// Where a file stopped making sense (the partial tail of a killed writer): the file and
    /// the byte offset. The messages before it are kept.
    pub truncated: Option<(PathBuf, u64)>,
}

/// `dir/name` for a file a bag's metadata lists, only when it stays inside `dir`: no absolute
/// path, no `..`, no symbolic link leading out.
pub(super) fn file_in(dir: &Path, name: &str) -> Result<PathBuf, BagError> {
    let meta = dir.join("metadata.yaml");
    let plain = !name.is_empty() && Path::new(name).components().all(|c| matches!(c, Component::Normal(_)));
    if !plain {
        return Err(io(&meta, &format!("relative_file_paths: {name:?} is not a file inside the bag directory")));
    }
    let full = dir.join(name);
    if let (Ok(real), Ok(root)) = (full.canonicalize(), dir.canonicalize()) {
        if !real.starts_with(&root) {
            return Err(io(&meta, &format!("relative_file_paths: {name:?} leads out of the bag directory (a link)")));
        }
    }
    Ok(full)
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
    if dir.is_file() {
        return read_bare_mcap(dir);
    }
    let (meta_path, meta) = load_metadata(dir)?;
    let info = &meta["rosbag2_bagfile_information"];
    let files = relative_files(info);
    if files.is_empty() {
        return Err(io(&meta_path, &"relative_file_paths lists no file"));
    }
    let mut messages = Vec::new();
    let mut truncated = None;
    for file in files {
        let path = file_in(dir, &file)?;
        let read = read_file(&path)?;
        messages.extend(read.messages);
        if let Some(at) = read.truncated_at {
            truncated.get_or_insert((path, at));
        }
    }
    let raw = match info["custom_data"]["config"].as_str() {
        Some(text) => serde_yaml::from_str(text).map_err(|e| io(&meta_path, &format!("custom_data.config: {e}"))),
        // A bag recorded by other tools (`ros2 bag record`) has no custom_data: the world's
        // latched parameters, if recorded, say what ran.
        None => config_from_parameters(&messages)
            .ok_or_else(|| {
                io(
                    &meta_path,
                    &"no custom_data.config and no readable /world/parameters message: the experiment cannot be known",
                )
            })
            .and_then(|raw| raw),
    };
    let experiment = raw.and_then(|raw| config::validate_file(&meta_path, &raw).map_err(|e| io(&meta_path, &e)));
    Ok(RecordedBag { experiment, messages, truncated })
}

/// A bare `.mcap` file, as rosbag2 also reads one: without `metadata.yaml`, the experiment
/// comes from the world's latched `/world/parameters` message in it.
fn read_bare_mcap(path: &Path) -> Result<RecordedBag, BagError> {
    let read = read_file(path)?;
    let experiment = config_from_parameters(&read.messages)
        .ok_or_else(|| {
            io(path, &"a bare .mcap without a readable /world/parameters message: the experiment cannot be known")
        })
        .and_then(|raw| raw.and_then(|raw| config::validate_file(path, &raw).map_err(|e| io(path, &e))));
    Ok(RecordedBag {
        experiment,
        messages: read.messages,
        truncated: read.truncated_at.map(|at| (path.to_path_buf(), at)),
    })
}

/// The config in the first `world/parameters` message, if any (an error if it is unreadable).
pub(super) fn config_from_parameters(messages: &[RawMessage]) -> Option<Result<config::RawParams, BagError>> {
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
/// trials it holds, every message checked at the wire boundary as a live one would be, and
/// the world's messages checked against each other.
pub fn read_bag(dir: &Path) -> Result<BagContents, BagError> {
    let RecordedBag { experiment, messages, truncated } = read_messages(dir)?;
    let experiment = experiment?;
    let session = Session::of(&experiment);
    let mut diags = Diagnostics::new(&experiment);
    let mut track = TrialTrack::new(&experiment.maze.grid);
    let mut rejected = 0;
    let mut topics = TopicIndex::new(experiment.seats());
    for (index, m) in messages.iter().enumerate() {
        let at = || format!("message {index} ({}, log time {} ns)", m.topic(), m.log_time);
        let impossible =
            |what: String| BagError::Impossible { path: dir.to_path_buf(), message: format!("{}: {what}", at()) };
        let accepted = match topics.get(m.topic()) {
            Some(Topic::State) => match checked::<WorldState, StepState>(m, &session) {
                Ok(s) => track.state(s).map_err(impossible)?,
                Err(()) => false,
            },
            Some(Topic::Outcome) => match checked::<TrialOutcome, TrialEnd>(m, &session) {
                Ok(e) => track.outcome(&e).map_err(impossible)?,
                Err(()) => false,
            },
            Some(Topic::Diagnostics(seat)) => {
                checked::<AgentDiagnostics, SeatDiagnostics>(m, &session).is_ok_and(|d| diags.add(seat, &d))
            }
            _ => true,
        };
        rejected += usize::from(!accepted);
    }
    track.finish();
    let played = std::mem::take(&mut track.played);
    let mut warnings = std::mem::take(&mut track.warnings);
    if track.jumps > 0 {
        warnings.push(format!("{} moves of more than one cell (the p0 leak of B1, MODEL.md §5.1)", track.jumps));
    }
    if let Some((file, at)) = truncated {
        let n = played.len();
        warnings.insert(0, format!("{}: truncated at byte {at}; {n} complete trials read before it", file.display()));
    }
    drop(track);
    let (trials_csv, outcomes_csv) = diags.rows(&experiment, &played);
    Ok(BagContents { experiment, trials_csv, outcomes_csv, rejected, warnings, trials: played.len() })
}

/// The trials a bag's world messages describe, checked against each other as they come.
/// States are in order among themselves, and outcomes among themselves, but not with each
/// other: a recorder may take a trial's outcome before its last states (other topic, other
/// delivery). An outcome therefore waits for the states it counts before the trial is played.
struct TrialTrack<'g> {
    grid: &'g crate::maze::Grid,
    /// Trials not played yet: cells per seat, the last step shown, and the outcome if it came.
    open: BTreeMap<TrialKey, OpenTrial>,
    /// Played trials and their steps.
    ended: BTreeMap<TrialKey, usize>,
    played: Vec<PlayedTrial>,
    warnings: Vec<String>,
    jumps: usize,
}

#[derive(Default)]
struct OpenTrial {
    paths: Vec<Vec<Cell>>,
    last: u32,
    end: Option<TrialEnd>,
}

impl<'g> TrialTrack<'g> {
    fn new(grid: &'g crate::maze::Grid) -> Self {
        Self { grid, open: BTreeMap::new(), ended: BTreeMap::new(), played: Vec::new(), warnings: Vec::new(), jumps: 0 }
    }

    /// One world state: its step follows the trial's last one (a recording may begin within a
    /// trial); a seat that moved further than one cell is counted (the p0 leak of B1,
    /// MODEL.md §5.1, makes it possible, about once in 400 000 steps).
    fn state(&mut self, s: StepState) -> Result<bool, String> {
        let key = s.key.trial;
        if let Some(&steps) = self.ended.get(&key) {
            // The state of a step nobody answered may trail its trial's outcome.
            return if s.key.step as usize == steps + 1 {
                Ok(true)
            } else {
                Err(format!("a state of {key} after its outcome"))
            };
        }
        self.play_earlier(key);
        let trial = self.open.entry(key).or_default();
        if trial.paths.is_empty() {
            trial.paths = vec![Vec::new(); s.cells.len()];
        }
        if trial.last != 0 && s.key.step != trial.last + 1 {
            return Err(format!("step {} of {key} follows step {}", s.key.step, trial.last));
        }
        if let Some(e) = trial.end.as_ref().filter(|e| s.key.step as usize > e.steps + 1) {
            return Err(format!("a state of {key} at step {} after its outcome of {} steps", s.key.step, e.steps));
        }
        if trial.last == 0 && s.key.step != 1 {
            self.warnings.push(format!("{key}: the recording begins at step {}", s.key.step));
        }
        trial.last = s.key.step;
        for (path, &cell) in trial.paths.iter_mut().zip(&s.cells) {
            if let Some(&prev) = path.last() {
                if !crate::maze::Move::ALL.iter().any(|&m| self.grid.step(prev, m) == cell) {
                    self.jumps += 1;
                }
            }
            path.push(cell);
        }
        self.play_if_complete(key);
        Ok(true)
    }

    /// One trial outcome: the first of its trial; the trial is played once its states are in.
    fn outcome(&mut self, e: &TrialEnd) -> Result<bool, String> {
        let trial = self.open.entry(e.key).or_default();
        if self.ended.contains_key(&e.key) || trial.end.is_some() {
            return Err(format!("a second outcome of {}", e.key));
        }
        // A trial ends after its last shown step (a move), or at a step nobody answered.
        if trial.last as usize > e.steps + 1 {
            return Err(format!("{} ends after {} steps, but its last state was step {}", e.key, e.steps, trial.last));
        }
        trial.end = Some(e.clone());
        self.play_if_complete(e.key);
        Ok(true)
    }

    /// Plays `key` when its outcome and every state it counts are in.
    fn play_if_complete(&mut self, key: TrialKey) {
        let ready =
            self.open.get(&key).is_some_and(|t| t.end.as_ref().is_some_and(|e| t.last as usize >= e.steps.max(1)));
        if ready {
            self.play(key);
        }
    }

    /// A state of `key` came: no more states of earlier trials will (states are in order), so
    /// those whose outcome is in are played (a recording that began after their states).
    fn play_earlier(&mut self, key: TrialKey) {
        let earlier: Vec<TrialKey> = self.open.range(..key).filter(|(_, t)| t.end.is_some()).map(|(k, _)| *k).collect();
        for k in earlier {
            self.play(k);
        }
    }

    fn play(&mut self, key: TrialKey) {
        let Some(OpenTrial { mut paths, end: Some(e), .. }) = self.open.remove(&key) else { return };
        if paths.is_empty() {
            paths = vec![Vec::new(); e.final_cells.len()];
        }
        paths.iter_mut().zip(&e.final_cells).for_each(|(p, &c)| p.push(c));
        self.ended.insert(key, e.steps);
        self.played.push(PlayedTrial::new(&e, paths));
    }

    /// The end of the recording: trials whose outcome came but not all their states are
    /// played with the states there are, and said so.
    fn finish(&mut self) {
        let waiting: Vec<(TrialKey, u32, usize)> =
            self.open.iter().filter_map(|(k, t)| t.end.as_ref().map(|e| (*k, t.last, e.steps))).collect();
        for (key, last, steps) in waiting {
            self.warnings.push(format!(
                "{key}: the recording holds its outcome ({steps} steps) but its states only to step {last}"
            ));
            self.play(key);
        }
    }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dyad::TrialResult;
    use crate::maze::{Goal, Maze};
    use crate::protocol::StepKey;

    fn state(maze: &Maze, trial: u32, step: u32, cells: [usize; 2]) -> StepState {
        let cells: Vec<Cell> = cells.iter().map(|&n| maze.grid.cell(n).unwrap()).collect();
        StepState {
            key: StepKey { trial: TrialKey::new(1, trial), step },
            observed: cells.clone(),
            cells,
            last_moves: vec![None; 2],
        }
    }

    fn end(maze: &Maze, trial: u32, steps: usize) -> TrialEnd {
        let ten = maze.grid.cell(10).unwrap();
        TrialEnd {
            key: TrialKey::new(1, trial),
            result: TrialResult::Success(Goal::Red),
            steps,
            final_cells: vec![ten, ten],
            reason: None,
        }
    }

    /// A recorder may take an outcome before its trial's last states, and the next trial's
    /// first state before the outcome: the trials are the same as in order.
    #[test]
    fn an_outcome_recorded_before_its_last_states_gives_the_same_trials() {
        let maze = Maze::paper();
        let in_order = {
            let mut t = TrialTrack::new(&maze.grid);
            t.state(state(&maze, 1, 1, [19, 3])).unwrap();
            t.state(state(&maze, 1, 2, [18, 7])).unwrap();
            t.outcome(&end(&maze, 1, 2)).unwrap();
            t.state(state(&maze, 2, 1, [19, 3])).unwrap();
            t.finish();
            t.played
        };
        let mut t = TrialTrack::new(&maze.grid);
        t.state(state(&maze, 1, 1, [19, 3])).unwrap();
        t.outcome(&end(&maze, 1, 2)).unwrap();
        assert!(t.played.is_empty(), "played before its last state");
        t.state(state(&maze, 1, 2, [18, 7])).unwrap();
        t.state(state(&maze, 2, 1, [19, 3])).unwrap();
        t.finish();
        let view = |p: &[PlayedTrial]| p.iter().map(|t| (t.key, t.t_end, t.paths.clone())).collect::<Vec<_>>();
        assert_eq!(view(&t.played), view(&in_order));
        assert!(t.warnings.is_empty(), "{:?}", t.warnings);
        // Still impossible: a state two steps past its outcome.
        assert!(t.state(state(&maze, 1, 4, [10, 10])).is_err());
    }
}
