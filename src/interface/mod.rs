//! The ROS 2 interface of the project: message types mirroring `msg/*.msg` (the source of
//! truth), their CDR encoding (XCDR1, little endian, as rmw and RustDDS use on the wire and
//! rosbag2 stores), and the wire boundary ([`boundary`]) where messages received from
//! untrusted peers become checked protocol values.
//!
//! No DDS here: the nodes wire these types to topics.

pub mod boundary;
pub mod cdr;
pub mod from_core;
pub mod msg_def;
pub mod msgs;
pub mod schema;
pub mod std_types;
pub mod topics;

pub use cdr::{decode, encode};
pub use msgs::{AgentAction, AgentDiagnostics, MazeLayout, RosMessage, Time, TrialOutcome, WorldState};
