//! Golden traces of the authors' code: format, forced-draw replay and comparison.

pub mod format;
pub mod replay;

pub use format::{load, Trace};
pub use replay::{replay, ReplayReport, ABS_TOL, REL_TOL};
