//! placeholder
pub mod error;
pub mod numeric;
pub mod engine;
pub mod maze;
