//! placeholder
pub mod error;
pub mod numeric;
pub mod engine;
pub mod maze;
pub mod dyad;
pub mod trace;
pub mod config;
pub mod metrics;
pub mod batch;
pub mod summary;
pub mod output;
pub mod analysis;
pub mod plot;
