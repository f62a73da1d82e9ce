//! Experiment configuration (MODEL.md §11) in the ROS 2 parameter-file shape:
//!
//! ```yaml
//! /**:
//!   ros__parameters:
//!     experiment: sim1_leaderless
//!     runs: 100
//!     ...
//! ```
//!
//! The file and the command line's overrides (`-p name:=value`, `simulate --trials`) are merged
//! into one parameter tree ([`ParamTree`]) before anything is parsed. A node takes its own
//! parameters out of it ([`NodeParams`]); the rest is parsed once into [`RawParams`] and
//! validated into an [`Experiment`] that carries the run plan (seed, runs). Unknown keys,
//! values of the wrong type and values out of range are errors that name the dotted key, the
//! value and where it came from (the file, or the command-line argument).

pub(crate) mod node_params;
pub(crate) mod raw;
mod tree;
mod validate;

pub use node_params::{
    AgentParams, LiveViewParams, NodeParams, ParticipantParams, Partner, RecorderParams, WorldParams, MAX_SECONDS,
};
pub use raw::{RawAgent, RawChanges, RawMaze, RawParams};
pub(crate) use tree::read_limited;
pub use tree::{ParamSource, ParamTree, MAX_DEPTH, MAX_FILE_BYTES};
pub use validate::{limits, validate, validate_file};

use crate::dyad::Experiment;
use crate::error::ConfigError;
use crate::ros_args::RosArgs;
use std::path::{Path, PathBuf};

/// A parsed and validated configuration, with what it was parsed from.
#[derive(Debug, Clone)]
pub struct ExperimentConfig {
    /// Where it came from.
    pub file: PathBuf,
    /// The node key it was found under (e.g. `/**`).
    pub node: String,
    /// The parameters as parsed (defaults filled in, overrides applied): provenance for
    /// outputs, not read by the simulation.
    pub raw: RawParams,
    /// The validated experiment.
    pub experiment: Experiment,
}

impl ParamTree {
    /// Parses and validates the experiment from what the tree holds.
    pub fn experiment(&self) -> Result<ExperimentConfig, ConfigError> {
        let raw: RawParams = self.deserialize()?;
        let experiment = validate(&raw, &|key| self.source_of(key))?;
        Ok(ExperimentConfig { file: self.file().to_path_buf(), node: self.node().to_string(), raw, experiment })
    }

    /// The last `--params-file` of a ROS command line with its `-p` overrides merged in.
    pub fn from_ros_args(args: &RosArgs) -> Result<Self, ConfigError> {
        let Some(file) = args.params_files.last() else {
            return Err(ConfigError::Parse {
                origin: ParamSource::CommandLine("--ros-args".into()),
                message: "no --params-file given (e.g. --ros-args --params-file config/sim1_leaderless.yaml)".into(),
            });
        };
        let mut tree = ParamTree::load(file)?;
        for (name, value) in &args.params {
            tree.set(name, value, format!("-p {name}:={value}"))?;
        }
        Ok(tree)
    }
}

/// Reads, parses and validates a config file.
pub fn load(path: &Path) -> Result<ExperimentConfig, ConfigError> {
    ParamTree::load(path)?.experiment()
}

/// Parses and validates config text (`path` only names it in errors).
pub fn parse(path: &Path, text: &str) -> Result<ExperimentConfig, ConfigError> {
    ParamTree::parse(path, text)?.experiment()
}

/// A node's configuration: its own typed parameters and the experiment, from one command line.
#[derive(Debug, Clone)]
pub struct NodeConfig<P> {
    /// The node's own parameters.
    pub params: P,
    /// The experiment.
    pub experiment: ExperimentConfig,
}

/// Every node's own parameter names. A parameter file or a launch line shared by the nodes may
/// set any of them: each node reads its own and leaves the others', as ROS 2 nodes ignore
/// parameters they do not declare. Any other name is an experiment key, checked as such.
const NODE_PARAMETERS: [&[&str]; 5] =
    [WorldParams::NAMES, AgentParams::NAMES, RecorderParams::NAMES, ParticipantParams::NAMES, LiveViewParams::NAMES];

/// Whether `name` is a node's own parameter (any node's), not the experiment's.
pub fn is_node_parameter(name: &str) -> bool {
    NODE_PARAMETERS.iter().any(|names| names.contains(&name))
}

impl<P: NodeParams> NodeConfig<P> {
    /// Merges the parameter file and the `-p` overrides of `args`, takes the node's parameters
    /// out, sets other nodes' parameters aside and parses the experiment from the rest.
    pub fn from_ros_args(args: &RosArgs) -> Result<Self, ConfigError> {
        let mut tree = ParamTree::from_ros_args(args)?;
        let params = P::take(&mut tree)?;
        for name in NODE_PARAMETERS.iter().flat_map(|names| names.iter()).filter(|n| !P::NAMES.contains(n)) {
            if let Some((_, origin)) = tree.take(name) {
                log::debug!("{origin}: `{name}` is another node's parameter; not used here");
            }
        }
        // As ROS 2 nodes ignore undeclared parameters: a `-p` name that is neither this node's
        // nor the experiment's is ignored with one warning; in a parameter file it stays an error.
        for _ in 0..=args.params.len() {
            match tree.experiment() {
                Err(ConfigError::Parse { origin: ParamSource::CommandLine(given), message })
                    if message.contains("unknown field") =>
                {
                    let key = message.split('`').nth(1).unwrap_or_default().to_string();
                    if !tree.remove(&key) {
                        return Err(ConfigError::Parse { origin: ParamSource::CommandLine(given), message });
                    }
                    log::warn!("`{given}`: `{key}` is not a parameter of this node or the experiment; ignored");
                }
                other => return Ok(Self { params, experiment: other? }),
            }
        }
        Ok(Self { params, experiment: tree.experiment()? })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sim2() -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("config/sim2_leader_red.yaml")
    }

    #[test]
    fn overrides_reach_the_experiment_and_errors_name_the_argument() {
        let mut tree = ParamTree::load(&sim2()).unwrap();
        tree.set("white.alpha", "32.0", "-p white.alpha:=32.0".into()).unwrap();
        tree.set("trials", "5", "--trials 5".into()).unwrap();
        tree.set("seed", "77", "-p seed:=77".into()).unwrap();
        let cfg = tree.experiment().unwrap();
        assert_eq!(cfg.experiment.agents[0].precision.alpha, 32.0);
        assert_eq!((cfg.experiment.trials, cfg.experiment.seed, cfg.experiment.runs), (5, 77, 100));
        let mut bad = ParamTree::load(&sim2()).unwrap();
        bad.set("white.alpha", "-1.0", "-p white.alpha:=-1.0".into()).unwrap();
        let e = bad.experiment().unwrap_err().to_string();
        assert!(e.starts_with("command line `-p white.alpha:=-1.0`: `white.alpha` = -1.0"), "{e}");
        let mut typed = ParamTree::load(&sim2()).unwrap();
        typed.set("runs", "many", "-p runs:=many".into()).unwrap();
        let e = typed.experiment().unwrap_err().to_string();
        assert!(e.contains("command line `-p runs:=many`") && e.contains("`runs`"), "{e}");
        let mut unknown = ParamTree::load(&sim2()).unwrap();
        unknown.set("white.gamma", "1.0", "-p white.gamma:=1.0".into()).unwrap();
        let e = unknown.experiment().unwrap_err().to_string();
        assert!(e.contains("command line `-p white.gamma:=1.0`") && e.contains("white.gamma"), "{e}");
        // An error in the file names the file, even with overrides of other keys.
        let text = std::fs::read_to_string(sim2()).unwrap().replace("alpha: 128.0", "alpha: -2.0");
        let mut file_err = ParamTree::parse(Path::new("mine.yaml"), &text).unwrap();
        file_err.set("white.alpha", "32.0", "-p white.alpha:=32.0".into()).unwrap();
        let e = file_err.experiment().unwrap_err().to_string();
        assert!(e.starts_with("mine.yaml: `grey.alpha` = -2.0"), "{e}");
    }

    #[test]
    fn node_parameters_come_out_before_the_experiment_is_parsed() {
        let args = crate::ros_args::parse(
            ["--ros-args", "--params-file", &sim2().display().to_string(), "-p", "seat:=grey", "-p", "trials:=3"]
                .map(String::from),
        )
        .unwrap();
        let cfg = NodeConfig::<AgentParams>::from_ros_args(&args).unwrap();
        assert_eq!((cfg.params.seat, cfg.experiment.experiment.trials), (crate::maze::Seat::Grey, 3));
        // The world leaves the agent's `seat`.
        let world = NodeConfig::<WorldParams>::from_ros_args(&args).unwrap();
        assert_eq!(world.experiment.experiment.trials, 3);
        let mut typo = args.clone();
        typo.params.push(("step_periodd".into(), "0.5".into()));
        // As in ROS 2, an undeclared `-p` is ignored (with a warning); the file's keys stay strict.
        let ignored = NodeConfig::<WorldParams>::from_ros_args(&typo).unwrap();
        assert_eq!(ignored.experiment.experiment.trials, 3);
        typo.params.push(("white.alphaa".into(), "1.0".into()));
        assert!(NodeConfig::<WorldParams>::from_ros_args(&typo).is_ok());
    }
}
