//! Golden traces of the authors' code: format, forced-draw replay and comparison.

pub(crate) mod format;
pub(crate) mod replay;

pub use format::{load, Trace, TraceAgent, TraceSalience, TraceStep, TraceTrial};
pub use replay::{experiment_from_trace, replay, QuantityDiff, TraceReport, ABS_TOL, REL_TOL};
