//! Typed errors of the library.

use std::path::PathBuf;
use thiserror::Error;

/// A model could not be assembled from its parts.
#[derive(Debug, Error)]
pub enum ModelError {
    /// The parts are inconsistent; the message says which.
    #[error("invalid model: {0}")]
    Invalid(String),
}

/// An experiment configuration could not be read or is invalid.
#[derive(Debug, Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("{file}: cannot read: {source}")]
    Read {
        /// File path.
        file: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// The YAML is malformed, or has an unknown key or a value of the wrong type.
    #[error("{origin}: {message}")]
    Parse {
        /// The file, or the command-line argument, that holds it.
        origin: crate::config::ParamSource,
        /// Parser message (names the key, or the position in the file).
        message: String,
    },
    /// A value parsed but is out of range or inconsistent.
    #[error("{origin}: `{key}` = {value}: {reason}")]
    Invalid {
        /// The file, or the command-line argument, the value came from.
        origin: crate::config::ParamSource,
        /// Dotted key below `ros__parameters`.
        key: String,
        /// The offending value as written.
        value: String,
        /// What is wrong.
        reason: String,
    },
}

/// A simulation could not run.
#[derive(Debug, Error)]
pub enum SimError {
    /// Model assembly failed.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// A forced draw source (trace replay) ran out or is inconsistent.
    #[error("draw source: {0}")]
    Draw(String),
    /// A setting the computation asked for does not support.
    #[error("{field} = {value}: {why}")]
    Unsupported {
        /// The setting, as a config or the command line names it.
        field: &'static str,
        /// Its value.
        value: String,
        /// What is supported instead.
        why: &'static str,
    },
}

/// Figures could not be drawn.
#[derive(Debug, Error)]
pub enum PlotError {
    /// An input file is missing, unreadable or malformed.
    #[error("{0}")]
    Input(String),
    /// Drawing or writing a figure failed.
    #[error("{file}: {message}")]
    Draw {
        /// Figure file.
        file: PathBuf,
        /// Backend message.
        message: String,
    },
}

/// A message could not be encoded or decoded, or was rejected.
#[derive(Debug, Error)]
pub enum InterfaceError {
    /// CDR encoding failed.
    #[error("CDR encoding failed: {0}")]
    Encode(String),
    /// The bytes are not a valid CDR message of the expected type.
    #[error("malformed message: {0}")]
    Decode(String),
    /// The message decoded but is out of range, stale or from an unknown sender.
    #[error("rejected message: {0}")]
    Rejected(String),
}

/// A ROS 2 node could not start or run.
#[derive(Debug, Error)]
pub enum NodeError {
    /// Context, node, topic or endpoint creation failed, or bad arguments.
    #[error("setup: {0}")]
    Setup(String),
    /// The experiment config is invalid.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The simulation core failed.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// A peer did not appear in time.
    #[error("timeout: {0}")]
    Timeout(String),
    /// Publishing or reading failed, or an output could not be written.
    #[error("io: {0}")]
    Io(String),
}
