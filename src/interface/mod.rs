//! The ROS 2 interface of the project: message types mirroring `msg/*.msg` (the source of
//! truth), their CDR encoding (XCDR1, little endian, as rmw and RustDDS use on the wire and
//! rosbag2 stores), and the wire boundary ([`boundary`]) where messages received from
//! untrusted peers become checked protocol values.
//!
//! No DDS here: the nodes wire these types to topics.

pub mod boundary;
pub(crate) mod cdr;
pub mod from_core;
pub mod idl;
pub(crate) mod msg_def;
pub(crate) mod msgs;
pub(crate) mod schema;
pub(crate) mod std_types;
pub mod teleop;
pub mod topics;
pub mod type_description;
pub mod type_hash;

pub use cdr::{decode, encode, CDR_LE_HEADER};
pub use msg_def::{parse as parse_msg_definition, MsgDefinition, MsgField};
pub use msgs::{AgentAction, AgentDiagnostics, MazeLayout, RosMessage, Time, TrialOutcome, WorldState, PACKAGE};
pub use schema::MessageSchema;
pub use std_types::{
    agent_pose, cell_pose, maze_markers, ColorRGBA, CompressedImage, Header, Joy, Marker, MarkerArray, MeshFile, Point,
    Pose, PoseStamped, Quaternion, StdString, Twist, TypeName, UVCoordinate, MAZE_FRAME,
};
pub use topics::{Topic, TopicIndex, TopicQos, Typed};
