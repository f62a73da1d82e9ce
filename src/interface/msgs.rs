//! Rust mirrors of `msg/*.msg`: fields in `.msg` order, types by the ROS 2 rules
//! (`uint16[]` → `Vec<u16>`, `float64[4]` → `[f64; 4]`, nested messages → structs).
//! `tests/interface.rs` checks names, order and CDR bytes against the `.msg` files.

use crate::error::InterfaceError;
use serde::{Deserialize, Serialize};

/// ROS package of the messages.
pub const PACKAGE: &str = "interactive_inference_msgs";

/// A message type of this package.
pub trait RosMessage: Serialize + for<'de> Deserialize<'de> {
    /// Type name without the package, e.g. `WorldState`.
    const NAME: &'static str;
    /// The `.msg` text (also the MCAP `ros2msg` schema).
    const MSG_TEXT: &'static str;
}

/// `builtin_interfaces/Time`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Time {
    /// Seconds.
    pub sec: i32,
    /// Nanoseconds within the second.
    pub nanosec: u32,
}

impl Time {
    /// From nanoseconds since an epoch.
    pub fn from_nanos(ns: u64) -> Self {
        Self { sec: (ns / 1_000_000_000).min(i32::MAX as u64) as i32, nanosec: (ns % 1_000_000_000) as u32 }
    }
}

/// `MazeLayout.msg`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct MazeLayout {
    /// Stamp.
    pub stamp: Time,
    /// Experiment name.
    pub experiment: String,
    /// Grid height.
    pub n_rows: u32,
    /// Grid width.
    pub n_cols: u32,
    /// Rows of `.` and `#`.
    pub rows: Vec<String>,
    /// Red goal cell.
    pub red_goal: u16,
    /// Blue goal cell.
    pub blue_goal: u16,
    /// Corridor cells.
    pub corridor: Vec<u16>,
    /// Seat names.
    pub agent_names: Vec<String>,
    /// Start cells.
    pub agent_starts: Vec<u16>,
}

/// `WorldState.msg`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct WorldState {
    /// Stamp.
    pub stamp: Time,
    /// Run.
    pub run: u32,
    /// Trial.
    pub trial: u32,
    /// Step.
    pub step: u32,
    /// Cells per agent.
    pub cells: Vec<u16>,
    /// Own-position observations per agent.
    pub observed_cells: Vec<u16>,
    /// Moves executed at the previous step (0 at step 1).
    pub last_moves: Vec<u8>,
}

/// `AgentAction.msg`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct AgentAction {
    /// Stamp.
    pub stamp: Time,
    /// Seat name.
    pub agent: String,
    /// Run.
    pub run: u32,
    /// Trial.
    pub trial: u32,
    /// Step.
    pub step: u32,
    /// 1..5 (up, down, left, right, wait).
    pub r#move: u8,
    /// The partner's move in the sampled joint action, 0 if none.
    pub predicted_other_move: u8,
}

/// `AgentDiagnostics.msg`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct AgentDiagnostics {
    /// Stamp.
    pub stamp: Time,
    /// Seat name.
    pub agent: String,
    /// Run.
    pub run: u32,
    /// Trial.
    pub trial: u32,
    /// Step.
    pub step: u32,
    /// Goal of the agent's model this trial.
    pub goal: String,
    /// The trial's prior context belief.
    pub trial_prior: [f64; 4],
    /// Context posterior (BB, BR, RB, RR).
    pub context_belief: [f64; 4],
    /// Precision γ.
    pub precision: f64,
    /// Allowed policies (original numbers).
    pub allowed_policies: Vec<u16>,
    /// G per allowed policy.
    pub policy_values: Vec<f64>,
    /// Risk per allowed policy.
    pub policy_risk: Vec<f64>,
    /// Ambiguity per allowed policy.
    pub policy_ambiguity: Vec<f64>,
    /// π per allowed policy.
    pub policy_posterior: Vec<f64>,
    /// P(u).
    pub action_marginal: [f64; 25],
    /// Sampled joint action 1..25.
    pub joint_action: u8,
}

/// `TrialOutcome.msg`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct TrialOutcome {
    /// Stamp.
    pub stamp: Time,
    /// Run.
    pub run: u32,
    /// Trial.
    pub trial: u32,
    /// `red`, `blue` or `fail`.
    pub outcome: String,
    /// Decisions executed.
    pub steps: u32,
    /// Final cells per agent.
    pub final_cells: Vec<u16>,
    /// Why it failed (empty on success).
    pub reason: String,
}

macro_rules! ros_message {
    ($t:ident, $file:literal) => {
        impl RosMessage for $t {
            const NAME: &'static str = stringify!($t);
            const MSG_TEXT: &'static str = include_str!(concat!("../../msg/", $file));
        }
    };
}
ros_message!(MazeLayout, "MazeLayout.msg");
ros_message!(WorldState, "WorldState.msg");
ros_message!(AgentAction, "AgentAction.msg");
ros_message!(AgentDiagnostics, "AgentDiagnostics.msg");
ros_message!(TrialOutcome, "TrialOutcome.msg");

/// What a receiver checks an incoming message against.
#[derive(Debug, Clone)]
pub struct Expectation<'a> {
    /// Seat names in order.
    pub agents: &'a [String],
    /// Number of maze cells.
    pub n_cells: usize,
    /// The run, trial and step being played.
    pub run: u32,
    /// Trial.
    pub trial: u32,
    /// Step.
    pub step: u32,
}

fn reject(what: &str) -> InterfaceError {
    InterfaceError::Rejected(what.to_string())
}

impl AgentAction {
    /// Accepts only an action of a known agent for the step being played, with a valid move.
    pub fn validate(&self, e: &Expectation<'_>) -> Result<usize, InterfaceError> {
        let seat = e
            .agents
            .iter()
            .position(|a| *a == self.agent)
            .ok_or_else(|| reject(&format!("unknown agent {:?}", self.agent)))?;
        if (self.run, self.trial, self.step) != (e.run, e.trial, e.step) {
            return Err(reject(&format!(
                "{}: run/trial/step {}/{}/{} while {}/{}/{} is played",
                self.agent, self.run, self.trial, self.step, e.run, e.trial, e.step
            )));
        }
        self.validate_moves()?;
        Ok(seat)
    }

    /// The move is 1..5 and the predicted partner move 0..5, whatever step it answers.
    pub fn validate_moves(&self) -> Result<(), InterfaceError> {
        if !(1..=5).contains(&self.r#move) {
            return Err(reject(&format!("{}: move {} is not 1..5", self.agent, self.r#move)));
        }
        if self.predicted_other_move > 5 {
            return Err(reject(&format!("{}: predicted move {} is not 0..5", self.agent, self.predicted_other_move)));
        }
        Ok(())
    }
}

impl WorldState {
    /// Accepts only a state with one valid cell and move per agent.
    pub fn validate(&self, e: &Expectation<'_>) -> Result<(), InterfaceError> {
        let n = e.agents.len();
        if self.cells.len() != n || self.observed_cells.len() != n || self.last_moves.len() != n {
            return Err(reject(&format!(
                "{} cells, {} observations and {} moves for {n} agents",
                self.cells.len(),
                self.observed_cells.len(),
                self.last_moves.len()
            )));
        }
        if let Some(c) = self.cells.iter().chain(&self.observed_cells).find(|&&c| c == 0 || usize::from(c) > e.n_cells)
        {
            return Err(reject(&format!("cell {c} is not 1..{}", e.n_cells)));
        }
        if let Some(m) = self.last_moves.iter().find(|&&m| m > 5) {
            return Err(reject(&format!("move {m} is not 0..5")));
        }
        if self.step == 0 || self.trial == 0 || self.run == 0 {
            return Err(reject("run, trial and step are 1-based"));
        }
        Ok(())
    }
}

impl AgentDiagnostics {
    /// Accepts only finite numbers, a normalised belief and aligned per-policy lists.
    pub fn validate(&self) -> Result<(), InterfaceError> {
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        if !finite(&self.trial_prior) || !["red", "blue"].contains(&self.goal.as_str()) {
            return Err(reject(&format!("{}: bad goal {:?} or non-finite prior", self.agent, self.goal)));
        }
        if !finite(&self.context_belief) || !self.precision.is_finite() || !finite(&self.action_marginal) {
            return Err(reject(&format!("{}: non-finite belief, precision or action marginal", self.agent)));
        }
        if (self.context_belief.iter().sum::<f64>() - 1.0).abs() > 1e-6 {
            return Err(reject(&format!("{}: context belief does not sum to 1", self.agent)));
        }
        let k = self.allowed_policies.len();
        let lists = [&self.policy_values, &self.policy_risk, &self.policy_ambiguity, &self.policy_posterior];
        if lists.iter().any(|l| l.len() != k || !finite(l)) {
            return Err(reject(&format!("{}: per-policy lists are not {k} finite values", self.agent)));
        }
        Ok(())
    }
}
