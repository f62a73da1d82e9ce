//! Rust mirrors of `msg/*.msg`: fields in `.msg` order, types by the ROS 2 rules
//! (`uint16[]` → `Vec<u16>`, `float64[4]` → `[f64; 4]`, nested messages → structs).
//! `tests/interface.rs` checks names, order and CDR bytes against the `.msg` files.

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
