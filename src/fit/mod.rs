//! Fitting the model to a recorded seat (issue 12, decision 0025; the equations are in
//! `docs/fitting.md`). The recorded moves of one seat are treated as the choices of the model
//! agent of that seat's role that saw exactly what the seat saw: the world's states (its own
//! and the partner's positions, the partner's moves) and the trials' outcomes.
//!
//! - [`record`]: what the seat saw and did ([`SeatRecord`]); the bag layer decodes it.
//! - [`forced_draws`]: a particle's draws, the own move forced to the recorded one.
//! - [`filter`]: the per-move likelihood by a particle filter over the agent's private draws.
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
pub mod params;
pub mod record;
pub mod recovery;
pub mod simulated;

pub use baseline::{fit_baseline, BaselineFit};
pub use compare::{compare, winner, ModelScore, MODELS};
pub use estimate::{fit, Fit, FitSpec, IntervalMethod, ParamEstimate};
pub use filter::{
    session_likelihood, session_likelihood_sharing, table_memos, FilterSettings, MoveScore, SessionLikelihood,
};
pub use params::{FitParam, Scale};
pub use record::{RecordedTrial, SeatRecord};
pub use recovery::{recover, stats, truth_range, RecoveryRow, RecoveryStats};
pub use simulated::simulated_record;
