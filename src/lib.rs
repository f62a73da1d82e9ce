//! placeholder
pub mod error;
pub mod numeric;
pub mod engine;
pub mod maze;
pub mod dyad;
pub mod trace;
