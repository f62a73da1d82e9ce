//! The `ros2msg` schema of every message type the nodes publish: its `.msg` text followed by
//! every dependency, as MCAP files (rosbag2, Foxglove) carry it.

use super::std_types::TypeName;
use serde::Serialize;

/// A message type with its `.msg` text (the MCAP `ros2msg` schema).
pub trait MessageSchema: TypeName + Serialize {
    /// Full schema: the `.msg` text, then every dependency after a separator line.
    fn schema() -> String;
}

const SEPARATOR: &str = "================================================================================";
fn with_time_dependency(text: &str) -> String {
    format!("{}\n{SEPARATOR}\n{}", text.trim_end(), std_schemas::TIME)
}

macro_rules! message_schema {
    ($($t:ty),*) => {
        $(impl MessageSchema for $t {
            fn schema() -> String {
                with_time_dependency(<$t as super::RosMessage>::MSG_TEXT)
            }
        })*
    };
}
message_schema!(super::MazeLayout, super::WorldState, super::AgentAction, super::AgentDiagnostics, super::TrialOutcome);

/// Dependency sections (`MSG: name` and its text) of the standard types we publish.
mod std_schemas {
    pub const HEADER: &str = "MSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n";
    pub const TIME: &str = "MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n";
    pub const DURATION: &str = "MSG: builtin_interfaces/Duration\nint32 sec\nuint32 nanosec\n";
    pub const POSE: &str = "MSG: geometry_msgs/Pose\nPoint position\nQuaternion orientation\n";
    pub const POINT: &str = "MSG: geometry_msgs/Point\nfloat64 x\nfloat64 y\nfloat64 z\n";
    pub const QUATERNION: &str = "MSG: geometry_msgs/Quaternion\nfloat64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n";
    pub const VECTOR3: &str = "MSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n";
    pub const COLOR: &str = "MSG: std_msgs/ColorRGBA\nfloat32 r\nfloat32 g\nfloat32 b\nfloat32 a\n";
    pub const COMPRESSED_IMAGE: &str =
        "MSG: sensor_msgs/CompressedImage\nstd_msgs/Header header\nstring format\nuint8[] data\n";
    pub const UV: &str = "MSG: visualization_msgs/UVCoordinate\nfloat32 u\nfloat32 v\n";
    pub const MESH_FILE: &str = "MSG: visualization_msgs/MeshFile\nstring filename\nuint8[] data\n";
    /// `visualization_msgs/Marker` as of Jazzy (constants left out: decoders need only fields).
    pub const MARKER: &str = "MSG: visualization_msgs/Marker\nstd_msgs/Header header\nstring ns\nint32 id\nint32 type\nint32 action\n\
        geometry_msgs/Pose pose\ngeometry_msgs/Vector3 scale\nstd_msgs/ColorRGBA color\nbuiltin_interfaces/Duration lifetime\n\
        bool frame_locked\ngeometry_msgs/Point[] points\nstd_msgs/ColorRGBA[] colors\nstring texture_resource\n\
        sensor_msgs/CompressedImage texture\nUVCoordinate[] uv_coordinates\nstring text\nstring mesh_resource\n\
        MeshFile mesh_file\nbool mesh_use_embedded_materials\n";
}

fn with_dependencies(text: &str, deps: &[&str]) -> String {
    std::iter::once(text).chain(deps.iter().copied()).collect::<Vec<_>>().join(&format!("{SEPARATOR}\n"))
}

impl MessageSchema for super::std_types::PoseStamped {
    fn schema() -> String {
        use std_schemas::*;
        with_dependencies("std_msgs/Header header\ngeometry_msgs/Pose pose\n", &[HEADER, TIME, POSE, POINT, QUATERNION])
    }
}

impl MessageSchema for super::std_types::MarkerArray {
    fn schema() -> String {
        use std_schemas::*;
        with_dependencies(
            "Marker[] markers\n",
            &[MARKER, HEADER, TIME, POSE, POINT, QUATERNION, VECTOR3, COLOR, DURATION, COMPRESSED_IMAGE, UV, MESH_FILE],
        )
    }
}

impl MessageSchema for super::std_types::Twist {
    fn schema() -> String {
        use std_schemas::*;
        with_dependencies("Vector3 linear\nVector3 angular\n", &[VECTOR3])
    }
}

impl MessageSchema for super::std_types::Joy {
    fn schema() -> String {
        use std_schemas::*;
        with_dependencies("std_msgs/Header header\nfloat32[] axes\nint32[] buttons\n", &[HEADER, TIME])
    }
}

impl MessageSchema for super::std_types::StdString {
    fn schema() -> String {
        "string data\n".to_string()
    }
}
