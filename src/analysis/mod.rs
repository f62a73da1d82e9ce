//! Analyses of played trials, all pure: the per-trial metrics of MODEL.md §12 ([`metrics`]), the
//! per-trial series across runs ([`summary`]), the deterministic trial-1 policy values and the
//! leader's signalling sweep ([`policy_values`]), and `trials.csv` rows rebuilt from messages
//! (a live world's, or a bag's: [`rows`]).

pub mod metrics;
pub mod policy_values;
pub mod rows;
pub mod summary;

pub use policy_values::{
    deterministic_goal, first_step, leader_belief, signalling_sweep, FirstStep, SweepRow, SWEEP_GRID,
};
