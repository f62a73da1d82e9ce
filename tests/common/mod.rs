//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::PathBuf;

/// `tests/fixtures/NAME`.
pub fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests").join("fixtures").join(name)
}

/// `config/NAME`.
pub fn config(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("config").join(name)
}

/// Every golden trace.
pub const TRACES: [&str; 5] = [
    "trace_FF_rep100.json",
    "trace_RL_rep100.json",
    "trace_LF_RED_rep100.json",
    "trace_LF_BLUE_rep100.json",
    "trace_KL_rep100.json",
];

/// `|a − b| ≤ abs` or relative difference ≤ `rel`.
pub fn close(a: f64, b: f64, rel: f64, abs: f64) -> bool {
    let d = (a - b).abs();
    d <= abs || d <= rel * a.abs().max(b.abs())
}
pub mod dds;
