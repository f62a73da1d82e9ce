//! Fitting the model to a recorded seat (issue 12, decision 0025; the equations are in
//! `docs/fitting.md`). The recorded moves of one seat are treated as the choices of the model
//! agent of that seat's role that saw exactly what the seat saw: the world's states (its own
//! and the partner's positions, the partner's moves) and the trials' outcomes.
//!
//! - [`record`]: what the seat saw and did ([`SeatRecord`]); the bag layer decodes it.
//! - [`forced_draws`]: a particle's draws, the own move forced to the recorded one.
//! - [`filter`]: the per-move likelihood by a particle filter over the agent's private draws.
//! - [`mean_field`], [`mean_field_session`]: the deterministic alternative, the mean-field
//!   agent whose private draws are replaced by their distributions (decision 0029);
//!   [`mean_field_seat`]: that agent as a simulated participant.
//! - [`params`]: the parameters a fit estimates, their scales and ranges.
//! - [`simulated`]: a seat's record of a simulated session (recovery studies, benchmarks).
//! - [`recovery`]: simulated participants fitted, and how well the truth comes back.
//! - [`baseline`]: a model-free baseline (softmax over the distance to the nearer button).
//! - [`compare`](mod@compare): the reference model, its controls and the baseline by AIC and BIC.
//! - [`laplace`]: joint intervals of several parameters (Laplace approximation).
//! - [`estimate`]: maximum likelihood with profile intervals, AIC and BIC.
//!
//! Pure: no files, no clock; the filter's islands run on threads.

pub mod baseline;
pub mod compare;
pub mod estimate;
pub mod filter;
pub mod forced_draws;
pub mod laplace;
pub mod mean_field;
pub mod mean_field_seat;
pub mod mean_field_session;
pub mod params;
pub mod record;
pub mod recovery;
pub mod simulated;

pub use baseline::{fit_baseline, BaselineFit};
pub use compare::{compare, winner, ModelScore, MODELS};
pub use estimate::{fit, Fit, FitSpec, IntervalMethod, ParamEstimate};
pub use filter::{
    session_likelihood, session_likelihood_sharing, table_memos, FilterSettings, LikelihoodMethod, MoveScore,
    SessionLikelihood,
};
pub use mean_field_seat::{simulated_mean_field_record, simulated_mean_field_session};
pub use mean_field_session::mean_field_likelihood;
pub use params::{FitParam, Scale};
pub use record::{RecordedTrial, SeatRecord};
pub use recovery::{recover, stats, truth_range, Cohort, RecoveryRow, RecoveryStats};
pub use simulated::simulated_record;
