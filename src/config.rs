//! Experiment configuration files (MODEL.md §11) in the ROS 2 parameter-file shape:
//!
//! ```yaml
//! /**:
//!   ros__parameters:
//!     experiment: sim1_leaderless
//!     runs: 100
//!     ...
//! ```
//!
//! Unknown keys and values of the wrong type are rejected by the parser (with line and
//! column); values that parse but make no sense are rejected by [`validate`] with the file,
//! the dotted key and the value.

use crate::dyad::{AgentSetup, BetweenTrialParams, ChangeOfMind, Experiment, NewBelief};
use crate::engine::PrecisionParams;
use crate::error::ConfigError;
use crate::maze::{policies, Cell, Goal, Grid, Maze, ModelVariant, Role, Seat};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The `ros__parameters` of an experiment file, as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawParams {
    /// Short name used in outputs.
    pub experiment: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// Base seed of the batch.
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// Runs (repetitions) per batch.
    #[serde(default = "default_runs")]
    pub runs: usize,
    /// Trials per run.
    #[serde(default = "default_trials")]
    pub trials: usize,
    /// Rebuild A, C and follower goal samples every this many trials.
    #[serde(default = "default_rebuild")]
    pub rebuild_every: usize,
    /// Maze.
    #[serde(default)]
    pub maze: RawMaze,
    /// `red`, `blue` or `none` (no leader).
    #[serde(default = "default_goal")]
    pub joint_goal: String,
    /// Agent 1.
    pub white: RawAgent,
    /// Agent 2.
    pub grey: RawAgent,
    /// Variant switches.
    #[serde(default)]
    pub variant: ModelVariant,
    /// Between-trial rule.
    #[serde(default)]
    pub between_trials: BetweenTrialParams,
    /// Changes of mind.
    #[serde(default)]
    pub changes_of_mind: Option<RawChanges>,
}

fn default_seed() -> u64 {
    1
}
fn default_runs() -> usize {
    100
}
fn default_trials() -> usize {
    30
}
fn default_rebuild() -> usize {
    2
}
fn default_goal() -> String {
    "none".into()
}

/// The maze section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RawMaze {
    /// Grid rows of `.` and `#`.
    pub rows: Vec<String>,
    /// Red goal cell number.
    pub red_goal: usize,
    /// Blue goal cell number.
    pub blue_goal: usize,
    /// Corridor cells that make a path "short".
    pub corridor: Vec<usize>,
    /// Planning horizon (steps per trial).
    pub horizon: usize,
    /// `paper` for the 25 plans of MODEL.md §6.1, or plans as `WHITE/GREY` move letters.
    pub plans: Vec<String>,
}

impl Default for RawMaze {
    fn default() -> Self {
        Self {
            rows: policies_default_rows(),
            red_goal: 10,
            blue_goal: 12,
            corridor: vec![7, 11, 15],
            horizon: 9,
            plans: vec!["paper".into()],
        }
    }
}

fn policies_default_rows() -> Vec<String> {
    crate::maze::grid::PAPER_ROWS.iter().map(|s| s.to_string()).collect()
}

/// One agent's section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawAgent {
    /// `leader` or `follower`.
    pub role: Role,
    /// Start cell number.
    pub start: usize,
    /// Precision shape α.
    pub alpha: f64,
    /// Precision rate β.
    #[serde(default = "default_beta")]
    pub beta: f64,
    /// Precision update rate λ.
    #[serde(default = "default_lambda")]
    pub lambda: f64,
    /// Precision iterations.
    #[serde(default = "default_iterations")]
    pub precision_iterations: usize,
    /// Trial-1 context belief (BB, BR, RB, RR); default by role (MODEL.md §9.3).
    #[serde(default)]
    pub initial_belief: Option<Vec<f64>>,
}

fn default_beta() -> f64 {
    4.0
}
fn default_lambda() -> f64 {
    0.25
}
fn default_iterations() -> usize {
    8
}

/// Changes of mind (MODEL.md §9.4), as parallel lists because ROS 2 parameters cannot hold
/// lists of maps.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawChanges {
    /// 1-based trials.
    pub trials: Vec<usize>,
    /// Whose belief changes (`white` or `grey`).
    #[serde(default = "default_seat")]
    pub agent: Seat,
    /// `opposite`, `blue` (1,0,0,0) or `red` (0,0,0,1).
    #[serde(default = "default_belief")]
    pub belief: String,
}

fn default_seat() -> Seat {
    Seat::White
}
fn default_belief() -> String {
    "opposite".into()
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct NodeSection {
    #[serde(rename = "ros__parameters")]
    params: RawParams,
}

/// A parsed and validated configuration.
#[derive(Debug, Clone)]
pub struct ExperimentConfig {
    /// Where it came from.
    pub file: PathBuf,
    /// The node key it was found under (e.g. `/**`).
    pub node: String,
    /// The parameters as written (after defaults).
    pub raw: RawParams,
    /// The validated experiment.
    pub experiment: Experiment,
}

/// Reads, parses and validates a config file.
pub fn load(path: &Path) -> Result<ExperimentConfig, ConfigError> {
    let text =
        std::fs::read_to_string(path).map_err(|source| ConfigError::Read { file: path.to_path_buf(), source })?;
    parse(path, &text)
}

/// Parses and validates config text (`path` only names it in errors).
pub fn parse(path: &Path, text: &str) -> Result<ExperimentConfig, ConfigError> {
    let parse_err = |message: String| ConfigError::Parse { file: path.to_path_buf(), message };
    let sections: BTreeMap<String, NodeSection> = serde_yaml::from_str(text).map_err(|e| parse_err(e.to_string()))?;
    if sections.len() != 1 {
        let keys: Vec<&String> = sections.keys().collect();
        return Err(parse_err(format!(
            "expected exactly one node section (e.g. `/**:`) holding `ros__parameters`, found {keys:?}"
        )));
    }
    let Some((node, section)) = sections.into_iter().next() else {
        return Err(parse_err("empty file".into()));
    };
    let raw = section.params;
    let experiment = validate(path, &raw)?;
    Ok(ExperimentConfig { file: path.to_path_buf(), node, raw, experiment })
}

/// Checks ranges and consistency and builds the [`Experiment`].
pub fn validate(path: &Path, raw: &RawParams) -> Result<Experiment, ConfigError> {
    let bad = |key: &str, value: &dyn std::fmt::Debug, reason: &str| ConfigError::Invalid {
        file: path.to_path_buf(),
        key: key.to_string(),
        value: format!("{value:?}"),
        reason: reason.to_string(),
    };
    if raw.experiment.trim().is_empty() {
        return Err(bad("experiment", &raw.experiment, "must not be empty"));
    }
    if raw.runs == 0 {
        return Err(bad("runs", &raw.runs, "must be at least 1"));
    }
    if raw.trials == 0 {
        return Err(bad("trials", &raw.trials, "must be at least 1"));
    }
    if raw.rebuild_every == 0 {
        return Err(bad("rebuild_every", &raw.rebuild_every, "must be at least 1"));
    }
    let m = &raw.maze;
    let grid = Grid::from_rows(&m.rows).map_err(|e| bad("maze.rows", &m.rows, &e))?;
    let cell = |key: &str, n: usize| {
        grid.cell(n).ok_or_else(|| bad(key, &n, &format!("no such cell: the maze has cells 1..{}", grid.n_cells())))
    };
    let red = cell("maze.red_goal", m.red_goal)?;
    let blue = cell("maze.blue_goal", m.blue_goal)?;
    if red == blue {
        return Err(bad("maze.blue_goal", &m.blue_goal, "must differ from maze.red_goal"));
    }
    let corridor = m.corridor.iter().map(|&n| cell("maze.corridor", n)).collect::<Result<Vec<Cell>, _>>()?;
    if m.horizon == 0 || m.horizon > 64 {
        return Err(bad("maze.horizon", &m.horizon, "must be between 1 and 64"));
    }
    let plans = if m.plans.len() == 1 && m.plans[0] == "paper" {
        if m.horizon != 9 {
            return Err(bad("maze.horizon", &m.horizon, "the paper's plans have horizon 9"));
        }
        policies::paper_plans()
    } else if m.plans.is_empty() {
        return Err(bad("maze.plans", &m.plans, "needs `paper` or at least one WHITE/GREY plan"));
    } else {
        m.plans
            .iter()
            .enumerate()
            .map(|(i, p)| policies::parse_plan(i as u16 + 1, p, m.horizon))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| bad("maze.plans", &m.plans, &e))?
    };
    let joint_goal = match raw.joint_goal.as_str() {
        "none" => None,
        "red" => Some(Goal::Red),
        "blue" => Some(Goal::Blue),
        other => return Err(bad("joint_goal", &other, "expected red, blue or none")),
    };
    let agent = |name: &str, a: &RawAgent| -> Result<AgentSetup, ConfigError> {
        let key = |k: &str| format!("{name}.{k}");
        let start = cell(&key("start"), a.start)?;
        if !(a.alpha > 0.0 && a.alpha.is_finite()) {
            return Err(bad(&key("alpha"), &a.alpha, "must be a positive number"));
        }
        if !(a.beta > 0.0 && a.beta.is_finite()) {
            return Err(bad(&key("beta"), &a.beta, "must be a positive number"));
        }
        if !(0.0..=1.0).contains(&a.lambda) {
            return Err(bad(&key("lambda"), &a.lambda, "must be in [0, 1]"));
        }
        if a.precision_iterations == 0 || a.precision_iterations > 1000 {
            return Err(bad(&key("precision_iterations"), &a.precision_iterations, "must be in 1..=1000"));
        }
        if a.role == Role::Leader && joint_goal.is_none() {
            return Err(bad(&key("role"), &"leader", "a leader needs joint_goal red or blue"));
        }
        let goal = joint_goal.unwrap_or(Goal::Red);
        let initial = match &a.initial_belief {
            None => crate::dyad::belief_update::initial_belief(a.role, goal),
            Some(v) => {
                let arr: [f64; 4] = v
                    .clone()
                    .try_into()
                    .map_err(|_| bad(&key("initial_belief"), v, "needs 4 entries (BB, BR, RB, RR)"))?;
                let total: f64 = arr.iter().sum();
                if arr.iter().any(|x| !x.is_finite() || *x < 0.0) || (total - 1.0).abs() > 1e-9 {
                    return Err(bad(&key("initial_belief"), v, "entries must be ≥ 0 and sum to 1"));
                }
                arr
            }
        };
        Ok(AgentSetup {
            role: a.role,
            start,
            precision: PrecisionParams {
                alpha: a.alpha,
                beta: a.beta,
                lambda: a.lambda,
                iterations: a.precision_iterations,
            },
            initial_belief: initial,
        })
    };
    let white = agent("white", &raw.white)?;
    let grey = agent("grey", &raw.grey)?;
    if joint_goal.is_some() && white.role != Role::Leader && grey.role != Role::Leader {
        return Err(bad("joint_goal", &raw.joint_goal, "set, but no agent has role leader"));
    }
    let b = &raw.between_trials;
    if !(b.eta >= 0.0 && b.eta.is_finite()) {
        return Err(bad("between_trials.eta", &b.eta, "must be ≥ 0"));
    }
    if !(0.25..=1.0).contains(&b.cap) {
        return Err(bad("between_trials.cap", &b.cap, "must be in [0.25, 1]"));
    }
    if !(0.0..=1.0).contains(&b.reset_threshold) {
        return Err(bad("between_trials.reset_threshold", &b.reset_threshold, "must be in [0, 1]"));
    }
    let mut changes_of_mind = Vec::new();
    if let Some(c) = &raw.changes_of_mind {
        let belief = match c.belief.as_str() {
            "opposite" => NewBelief::Opposite,
            "blue" => NewBelief::Fixed([1.0, 0.0, 0.0, 0.0]),
            "red" => NewBelief::Fixed([0.0, 0.0, 0.0, 1.0]),
            other => return Err(bad("changes_of_mind.belief", &other, "expected opposite, blue or red")),
        };
        for &trial in &c.trials {
            if trial == 0 || trial > raw.trials {
                return Err(bad("changes_of_mind.trials", &trial, &format!("must be in 1..={}", raw.trials)));
            }
            changes_of_mind.push(ChangeOfMind { trial, seat: c.agent, belief });
        }
    }
    Ok(Experiment {
        name: raw.experiment.clone(),
        maze: Maze { grid, red, blue, corridor },
        plans,
        agents: [white, grey],
        joint_goal,
        variant: raw.variant,
        trials: raw.trials,
        rebuild_every: raw.rebuild_every,
        between_trials: raw.between_trials,
        changes_of_mind,
    })
}
