//! What a run records: per step of an agent ([`StepRecord`]), per agent and trial
//! ([`AgentTrial`]), per trial ([`TrialRecord`]). These are the rows of the fixtures'
//! traces and of `steps.jsonl`, and what the metrics of MODEL.md §12 are computed from.
//! Lists are in seat order.

use crate::engine::Decision;
use crate::maze::salience::SalienceTables;
use crate::maze::{Cell, Context, Goal};
use std::sync::Arc;

/// Everything recorded about one agent's step (the fixture's step object).
#[derive(Debug, Clone, PartialEq)]
pub struct StepRecord {
    /// Step, 0-based.
    pub t: usize,
    /// Process states used at this step, after the exchange (own, context, other).
    pub state: [usize; 3],
    /// Observations used at this step, after the exchange.
    pub observations: [usize; 4],
    /// Own sampled joint action of the previous step, before correction.
    pub prev_sampled: Option<usize>,
    /// Previous joint action after the exchange put in the other's actual move.
    pub prev_corrected: Option<usize>,
    /// Private other position before the exchange resampled it.
    pub other_before_exchange: Option<usize>,
    /// Own observation of the other before the exchange overwrote it.
    pub other_obs_before_exchange: Option<usize>,
    /// Distribution the exchange resampled the private other position from.
    pub exchange_distribution: Option<Vec<f64>>,
    /// The engine's output.
    pub decision: Arc<Decision>,
    /// Sampled joint action (0-based).
    pub action: usize,
    /// Process states for the next step (before the next exchange); `None` at the horizon.
    pub next_state: Option<[usize; 3]>,
    /// Observations for the next step; `None` at the horizon. After a trial's last step the
    /// world reports final cells only, so the own-position entry there is the final cell.
    pub next_observations: Option<[usize; 4]>,
}

/// How a trial ended (MODEL.md §8, M1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TrialResult {
    /// Every seat on this goal.
    Success(Goal),
    /// Anything else.
    Fail,
}

impl TrialResult {
    /// `red`, `blue` or `fail`, as in outputs and on the wire.
    pub fn name(self) -> &'static str {
        match self {
            TrialResult::Success(g) => g.name(),
            TrialResult::Fail => "fail",
        }
    }

    /// The result of a name written by [`TrialResult::name`].
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "red" => Some(TrialResult::Success(Goal::Red)),
            "blue" => Some(TrialResult::Success(Goal::Blue)),
            "fail" => Some(TrialResult::Fail),
            _ => None,
        }
    }

    /// The reached goal on success.
    pub fn goal(self) -> Option<Goal> {
        match self {
            TrialResult::Success(g) => Some(g),
            TrialResult::Fail => None,
        }
    }
}

/// One agent's side of a trial.
#[derive(Debug, Clone)]
pub struct AgentTrial {
    /// Goal used by the model (leader's goal or follower's sample).
    pub goal: Goal,
    /// Belief used at the last model build.
    pub build_belief: Vec<f64>,
    /// The trial's raw prior belief `d2`.
    pub prior_belief: Vec<f64>,
    /// Normalised priors `D_f` of this trial.
    pub priors: Vec<Vec<f64>>,
    /// `ln C_g` of the model.
    pub ln_preferences: Vec<Vec<f64>>,
    /// Salience tables, on rebuild trials (shared with the model they were built for).
    pub salience: Option<Arc<SalienceTables>>,
    /// Private "true" context.
    pub true_context: Context,
    /// Belief handed to the next trial.
    pub next_belief: Vec<f64>,
    /// The failure-reset uniform this agent drew (after failures only).
    pub reset_draw: Option<f64>,
}

/// The dyad's play of one trial.
#[derive(Debug, Clone)]
pub struct TrialPlay {
    /// Steps of each agent, in seat order.
    pub steps: Vec<Vec<StepRecord>>,
    /// Number of executed steps.
    pub t_end: usize,
    /// Final own positions, in seat order.
    pub final_positions: Vec<Cell>,
    /// Outcome.
    pub outcome: TrialResult,
}

/// Everything recorded about a trial.
#[derive(Debug, Clone)]
pub struct TrialRecord {
    /// 1-based trial number.
    pub trial: usize,
    /// Whether the models were rebuilt before it.
    pub rebuild: bool,
    /// Per agent, in seat order.
    pub agents: Vec<AgentTrial>,
    /// The play.
    pub play: TrialPlay,
}

impl TrialRecord {
    /// The failure-reset uniforms of every agent, in seat order (after failures only).
    pub fn reset_draws(&self) -> Option<Vec<f64>> {
        (self.play.outcome == TrialResult::Fail)
            .then(|| self.agents.iter().map(|a| a.reset_draw.unwrap_or(0.0)).collect())
    }
}
