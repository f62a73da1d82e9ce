//! Every node's own parameters, typed (decision 0011): taken out of the merged parameter tree
//! before the experiment is parsed from what remains, so each value is parsed once and a bad
//! one is an error that names it, its value and where it came from (file or command line).

use super::tree::{ParamSource, ParamTree};
use crate::engine::PolicyFilter;
use crate::error::ConfigError;
use crate::maze::Seat;
use serde_yaml::Value;
use std::path::PathBuf;
use std::time::Duration;

/// The world node's parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldParams {
    /// Where `trials.csv`, `outcomes.csv` and `timing.txt` go.
    pub out: Option<PathBuf>,
    /// Longest wait for the actions of a step before the trial fails (default 10 s).
    pub step_timeout: Duration,
    /// Longest wait for the agents to appear (default 30 s).
    pub discovery_timeout: Duration,
    /// Readers besides the agents (observers, recorders) to wait for before starting.
    pub observers: usize,
    /// Shortest wall time per step, so that people can follow (default 0).
    pub step_period: Duration,
    /// A stopped session's record (a prelude file, written by `study --resume`): the world
    /// replays its trials and goes on with the next (decision 0020).
    pub resume_from: Option<PathBuf>,
}

/// The agent node's parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct AgentParams {
    /// The seat it takes.
    pub seat: Seat,
    /// A partner outside the model (a person, a replay) makes it re-plan at every step
    /// (decision 0012).
    pub partner: Partner,
    /// Longest wait for the world to appear.
    pub discovery_timeout: Duration,
    /// Readers of its topics besides the world to wait for.
    pub observers: usize,
    /// How long the agent waits without any message from the world before it leaves
    /// (default 30 s; keep it above the world's `step_timeout`).
    pub world_timeout: Duration,
    /// A stopped session's record: the agent replays its trials and goes on (decision 0020).
    pub resume_from: Option<PathBuf>,
}

/// The participant node's parameters (issue 10): a person's seat served as a web page.
#[derive(Debug, Clone, PartialEq)]
pub struct ParticipantParams {
    /// The seat the person takes.
    pub seat: Seat,
    /// Where the page is served: loopback unless set (`-p http_address:=0.0.0.0` for a tablet
    /// on the lab network).
    pub http_address: std::net::IpAddr,
    /// The page's port (default 8080).
    pub http_port: u16,
    /// Practice trials against a local model partner before the recorded ones (default 2).
    pub practice_trials: u32,
    /// `page` (default): the person reads the instructions and practises in the page first;
    /// `teleop`: the seat plays at once, moved by `cmd_vel` (Twist) or `joy` (Joy), and the
    /// page only shows the maze.
    pub teleop: bool,
    /// The world's step time limit, for the page's countdown (default 10 s, as the world's;
    /// 0 hides it). One `-p step_timeout:=…` serves both nodes.
    pub step_timeout: Duration,
    /// Longest wait for the world to appear once the person has read the instructions.
    pub discovery_timeout: Duration,
    /// Readers of its topics besides the world to wait for.
    pub observers: usize,
    /// How long it waits without any message from the world, while not waiting for the person,
    /// before it leaves (default 60 s).
    pub world_timeout: Duration,
    /// How long a trial's result stays on the page: the pause between trials (default 1.5 s).
    pub result_shown: Duration,
    /// Where each move is appended as a row (`responses.csv`, issue 10); none by default.
    pub responses: Option<PathBuf>,
    /// A stopped session's record: the seat goes on after its last ended trial (decision 0020).
    pub resume_from: Option<PathBuf>,
    /// A heading for the instructions (a study's "Block 2 of 4"); none by default.
    pub block_title: String,
    /// Whether more blocks follow this session: the end says so instead of "Session over".
    pub more_blocks: bool,
}

impl NodeParams for ParticipantParams {
    const NAMES: &'static [&'static str] = &[
        "seat",
        "http_address",
        "http_port",
        "practice_trials",
        "input",
        "step_timeout",
        "discovery_timeout",
        "observers",
        "world_timeout",
        "result_shown",
        "responses",
        "resume_from",
        "block_title",
        "more_blocks",
    ];
    fn take(tree: &mut ParamTree) -> Result<Self, ConfigError> {
        let seat = take_seat(tree)?;
        let http_address = take_address(tree, "http_address")?;
        let http_port = take_port(tree, "http_port", 8080)?;
        let practice_trials = match tree.take("practice_trials") {
            None => 2,
            Some((v, origin)) => v
                .as_u64()
                .filter(|&n| n <= 100)
                .map(|n| n as u32)
                .ok_or_else(|| invalid(origin, "practice_trials", &v, "expected a count 0..100"))?,
        };
        let teleop = match tree.take("input") {
            None => false,
            Some((v, origin)) => match text(&v) {
                Some("page") => false,
                Some("teleop") => true,
                _ => return Err(invalid(origin, "input", &v, "expected page or teleop")),
            },
        };
        Ok(Self {
            seat,
            teleop,
            http_address,
            http_port,
            practice_trials,
            step_timeout: take_seconds(tree, "step_timeout", 10.0, Positive::OrZero)?,
            discovery_timeout: take_seconds(tree, "discovery_timeout", 30.0, Positive::Strictly)?,
            observers: take_count(tree, "observers")?,
            world_timeout: take_seconds(tree, "world_timeout", 60.0, Positive::Strictly)?,
            result_shown: take_seconds(tree, "result_shown", 1.5, Positive::OrZero)?,
            responses: take_path(tree, "responses")?,
            resume_from: take_path(tree, "resume_from")?,
            block_title: match tree.take("block_title") {
                None => String::new(),
                Some((v, origin)) => text(&v)
                    .filter(|t| t.len() <= 200)
                    .map(str::to_string)
                    .ok_or_else(|| invalid(origin, "block_title", &v, "expected a text of at most 200 bytes"))?,
            },
            more_blocks: match tree.take("more_blocks") {
                None => false,
                Some((v, origin)) => {
                    v.as_bool().ok_or_else(|| invalid(origin, "more_blocks", &v, "expected true or false"))?
                }
            },
        })
    }
}

/// An IP address to listen on; loopback by default.
fn take_address(tree: &mut ParamTree, key: &str) -> Result<std::net::IpAddr, ConfigError> {
    match tree.take(key) {
        None => Ok(std::net::IpAddr::from([127, 0, 0, 1])),
        Some((v, origin)) => text(&v)
            .and_then(|a| a.parse().ok())
            .ok_or_else(|| invalid(origin, key, &v, "expected an IP address, e.g. 127.0.0.1")),
    }
}

/// A port to listen on (0: any free port).
fn take_port(tree: &mut ParamTree, key: &str, default: u16) -> Result<u16, ConfigError> {
    match tree.take(key) {
        None => Ok(default),
        Some((v, origin)) => v
            .as_u64()
            .and_then(|p| u16::try_from(p).ok())
            .ok_or_else(|| invalid(origin, key, &v, "expected a port 0..65535 (0: any free port)")),
    }
}

fn take_seat(tree: &mut ParamTree) -> Result<Seat, ConfigError> {
    match tree.take("seat") {
        None => Err(missing(tree, "seat", "white or grey")),
        Some((v, origin)) => {
            text(&v).and_then(Seat::from_name).ok_or_else(|| invalid(origin, "seat", &v, "expected white or grey"))
        }
    }
}

/// Who the agent plays with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Partner {
    /// Another agent of the model: the reference planning.
    Model,
    /// Anyone else: receding-horizon planning.
    External,
}

impl Partner {
    /// The policy filter this partner asks for, if it changes the experiment's.
    pub fn policy_filter(self) -> Option<PolicyFilter> {
        (self == Partner::External).then_some(PolicyFilter::RecedingHorizon)
    }
}

/// The recorder node's parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct RecorderParams {
    /// The bag directory (required).
    pub out: PathBuf,
    /// Longest wait for a world to appear.
    pub discovery_timeout: Duration,
    /// A resumed session's record: its trials are not played again, so not waited for.
    pub resume_from: Option<PathBuf>,
    /// How the bag is written: `ros_distro` (humble or jazzy) and `bag_compression` (none,
    /// zstd or lz4).
    pub bag: crate::bag::BagOptions,
}

/// The live view node's parameters: where its Foxglove WebSocket server listens.
#[derive(Debug, Clone, PartialEq)]
pub struct LiveViewParams {
    /// Loopback unless set (`-p address:=0.0.0.0` for the lab network).
    pub address: std::net::IpAddr,
    /// The port (default 8765, Foxglove's; 0: any free port).
    pub port: u16,
    /// Longest wait for a world to appear.
    pub discovery_timeout: Duration,
    /// A resumed session's record: its trials are not played again, so not waited for.
    pub resume_from: Option<PathBuf>,
}

impl NodeParams for LiveViewParams {
    const NAMES: &'static [&'static str] = &["address", "port", "discovery_timeout", "resume_from"];
    fn take(tree: &mut ParamTree) -> Result<Self, ConfigError> {
        Ok(Self {
            address: take_address(tree, "address")?,
            port: take_port(tree, "port", 8765)?,
            discovery_timeout: take_seconds(tree, "discovery_timeout", 30.0, Positive::Strictly)?,
            resume_from: take_path(tree, "resume_from")?,
        })
    }
}

/// Parameters a node declares: their names, and how they are read from the tree.
pub trait NodeParams: Sized {
    /// The names of the parameters, as given after `-p`.
    const NAMES: &'static [&'static str];
    /// Takes the node's parameters out of `tree`.
    fn take(tree: &mut ParamTree) -> Result<Self, ConfigError>;
}

impl NodeParams for WorldParams {
    const NAMES: &'static [&'static str] =
        &["out", "step_timeout", "discovery_timeout", "observers", "step_period", "resume_from"];
    fn take(tree: &mut ParamTree) -> Result<Self, ConfigError> {
        Ok(Self {
            out: take_path(tree, "out")?,
            step_timeout: take_seconds(tree, "step_timeout", 10.0, Positive::Strictly)?,
            discovery_timeout: take_seconds(tree, "discovery_timeout", 30.0, Positive::Strictly)?,
            observers: take_count(tree, "observers")?,
            step_period: take_seconds(tree, "step_period", 0.0, Positive::OrZero)?,
            resume_from: take_path(tree, "resume_from")?,
        })
    }
}

impl NodeParams for AgentParams {
    const NAMES: &'static [&'static str] =
        &["seat", "partner", "discovery_timeout", "observers", "world_timeout", "resume_from"];
    fn take(tree: &mut ParamTree) -> Result<Self, ConfigError> {
        let seat = take_seat(tree)?;
        let partner = match tree.take("partner") {
            None => Partner::Model,
            Some((v, origin)) => match text(&v) {
                Some("model") => Partner::Model,
                Some("external") => Partner::External,
                _ => return Err(invalid(origin, "partner", &v, "expected model or external")),
            },
        };
        Ok(Self {
            seat,
            partner,
            discovery_timeout: take_seconds(tree, "discovery_timeout", 30.0, Positive::Strictly)?,
            observers: take_count(tree, "observers")?,
            world_timeout: take_seconds(tree, "world_timeout", 30.0, Positive::Strictly)?,
            resume_from: take_path(tree, "resume_from")?,
        })
    }
}

impl NodeParams for RecorderParams {
    const NAMES: &'static [&'static str] =
        &["out", "discovery_timeout", "resume_from", "ros_distro", "bag_compression"];
    fn take(tree: &mut ParamTree) -> Result<Self, ConfigError> {
        Ok(Self {
            out: take_path(tree, "out")?.ok_or_else(|| missing(tree, "out", "the bag directory"))?,
            discovery_timeout: take_seconds(tree, "discovery_timeout", 30.0, Positive::Strictly)?,
            resume_from: take_path(tree, "resume_from")?,
            bag: take_bag_options(tree)?,
        })
    }
}

/// `ros_distro` (default jazzy) and `bag_compression` (default none) of a bag writer.
fn take_bag_options(tree: &mut ParamTree) -> Result<crate::bag::BagOptions, ConfigError> {
    use crate::bag::{Compression, Layout};
    let mut options = crate::bag::BagOptions::default();
    if let Some((v, origin)) = tree.take("ros_distro") {
        options.distro = text(&v)
            .and_then(|d| d.parse().ok())
            .ok_or_else(|| invalid(origin, "ros_distro", &v, "expected humble or jazzy"))?;
    }
    if let Some((v, origin)) = tree.take("bag_compression") {
        options.layout = match text(&v) {
            Some("none") => Layout::Chunked(Compression::None),
            Some("zstd") => Layout::Chunked(Compression::Zstd),
            Some("lz4") => Layout::Chunked(Compression::Lz4),
            _ => return Err(invalid(origin, "bag_compression", &v, "expected none, zstd or lz4")),
        };
    }
    Ok(options)
}

fn text(v: &Value) -> Option<&str> {
    v.as_str()
}

fn show(v: &Value) -> String {
    serde_yaml::to_string(v).map(|s| s.trim().to_string()).unwrap_or_default()
}

fn invalid(origin: ParamSource, key: &str, v: &Value, reason: &str) -> ConfigError {
    ConfigError::Invalid { origin, key: key.to_string(), value: show(v), reason: reason.to_string() }
}

fn missing(tree: &ParamTree, key: &str, what: &str) -> ConfigError {
    ConfigError::Invalid {
        origin: ParamSource::File(tree.file().to_path_buf()),
        key: key.to_string(),
        value: "<missing>".into(),
        reason: format!("required: -p {key}:=VALUE ({what})"),
    }
}

/// Whether zero seconds are allowed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Positive {
    Strictly,
    OrZero,
}

/// The longest time a node parameter may name (about 11.6 days): clocks plus this cannot
/// overflow, so a huge value is an error, not a panic.
pub const MAX_SECONDS: f64 = 1e6;

/// Seconds as a number (`10`, `0.5`), at most [`MAX_SECONDS`].
fn take_seconds(tree: &mut ParamTree, key: &str, default: f64, positive: Positive) -> Result<Duration, ConfigError> {
    let Some((v, origin)) = tree.take(key) else {
        return Ok(Duration::from_secs_f64(default));
    };
    let ok = |s: f64| s <= MAX_SECONDS && (s > 0.0 || (positive == Positive::OrZero && s == 0.0));
    let reason = match positive {
        Positive::Strictly => "expected a positive number of seconds, at most 1e6",
        Positive::OrZero => "expected a number of seconds ≥ 0, at most 1e6",
    };
    v.as_f64()
        .filter(|&s| ok(s))
        .and_then(|s| Duration::try_from_secs_f64(s).ok())
        .ok_or_else(|| invalid(origin, key, &v, reason))
}

fn take_count(tree: &mut ParamTree, key: &str) -> Result<usize, ConfigError> {
    let Some((v, origin)) = tree.take(key) else { return Ok(0) };
    v.as_u64()
        .and_then(|n| usize::try_from(n).ok())
        .ok_or_else(|| invalid(origin, key, &v, "expected a count (0, 1, 2, …)"))
}

fn take_path(tree: &mut ParamTree, key: &str) -> Result<Option<PathBuf>, ConfigError> {
    let Some((v, origin)) = tree.take(key) else { return Ok(None) };
    match text(&v) {
        Some(p) if !p.is_empty() => Ok(Some(PathBuf::from(p))),
        _ => Err(invalid(origin, key, &v, "expected a path")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tree(params: &[(&str, &str)]) -> ParamTree {
        let file = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("config/sim2_leader_red.yaml");
        let mut t = ParamTree::load(&file).unwrap();
        for (k, v) in params {
            t.set(k, v, format!("-p {k}:={v}")).unwrap();
        }
        t
    }

    #[test]
    fn node_parameters_are_typed_and_bad_ones_name_parameter_value_and_argument() {
        let w = WorldParams::take(&mut tree(&[("step_period", "0.5"), ("out", "x")])).unwrap();
        assert_eq!(
            (w.step_period, w.step_timeout, w.out),
            (Duration::from_millis(500), Duration::from_secs(10), Some("x".into()))
        );
        for (k, v, reason) in [
            ("step_timeout", "0", "positive"),
            ("step_timeout", "1e300", "positive"),
            ("discovery_timeout", "1e19", "positive"),
            ("step_period", "-1", "≥ 0"),
            ("observers", "-2", "count"),
            ("observers", "two", "count"),
        ] {
            let e = WorldParams::take(&mut tree(&[(k, v)])).unwrap_err().to_string();
            assert!(e.contains(&format!("command line `-p {k}:={v}`")) && e.contains(k) && e.contains(reason), "{e}");
        }
        let a = AgentParams::take(&mut tree(&[("seat", "grey"), ("partner", "external")])).unwrap();
        assert_eq!((a.seat, a.partner), (Seat::Grey, Partner::External));
        let e = AgentParams::take(&mut tree(&[("seat", "blue")])).unwrap_err().to_string();
        assert!(e.contains("`seat` = blue") && e.contains("white or grey"), "{e}");
        let e = AgentParams::take(&mut tree(&[])).unwrap_err().to_string();
        assert!(e.contains("seat") && e.contains("required"), "{e}");
        let e = RecorderParams::take(&mut tree(&[])).unwrap_err().to_string();
        assert!(e.contains("out") && e.contains("bag directory"), "{e}");
    }
}
