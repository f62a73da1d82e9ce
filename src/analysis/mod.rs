//! Analyses of played trials, all pure: the per-trial metrics of MODEL.md §12 (`metrics`:
//! [`trial_metrics`]), the per-trial series across runs (`summary`: [`summarize`]), the
//! deterministic trial-1 policy values and the leader's signalling sweep (`policy_values`:
//! [`first_step`], [`signalling_sweep`]), and `trials.csv` rows rebuilt from messages, a live
//! world's or a bag's (`rows`: [`Diagnostics`]).

pub(crate) mod metrics;
pub(crate) mod policy_values;
pub(crate) mod rows;
pub(crate) mod summary;

pub use metrics::{
    metrics_from_views, plan_classes, trial_metrics, AgentMetrics, AgentTrialView, FirstStepView, PathClass,
    TrialMetrics,
};
pub use policy_values::{
    deterministic_goal, first_step, leader_belief, signalling_sweep, FirstStep, SweepRow, SWEEP_GRID,
};
pub use rows::{outcome_line, Diagnostics, PlayedTrial, OUTCOMES_HEADER};
pub use summary::{block_mean, percentile, run_summaries, summarize, trimmed, RunSummary, TrialRow, TrialSummary};
