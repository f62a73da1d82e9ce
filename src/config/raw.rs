//! The shape of an experiment's `ros__parameters` as written in a parameter file (MODEL.md
//! §11, decision 0008). Parsed once from the merged parameter tree; validated into an
//! `Experiment` by `validate`.

use crate::dyad::BetweenTrialParams;
use crate::maze::{ModelVariant, Role, Seat};
use serde::{Deserialize, Serialize};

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
