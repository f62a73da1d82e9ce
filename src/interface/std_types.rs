//! Mirrors of the standard ROS 2 types the nodes publish for standard viewers (RViz, Foxglove):
//! `geometry_msgs/PoseStamped` per agent and a `visualization_msgs/MarkerArray` of the maze.
//! Layouts are ROS 2 Jazzy's (Marker with its texture and mesh fields); `tests/interface.rs`
//! checks the CDR bytes against rosbags' Jazzy type store.

use super::msgs::Time;
use serde::{Deserialize, Serialize};

/// A ROS type name (`package/msg/Name`) for topic creation.
pub trait TypeName {
    /// Package.
    const PACKAGE: &'static str;
    /// Type name.
    const NAME: &'static str;
    /// The full ROS type, `PACKAGE/msg/NAME` (as in bags and `ros2 topic info`).
    fn ros_type() -> String {
        format!("{}/msg/{}", Self::PACKAGE, Self::NAME)
    }
}

impl<T: super::RosMessage> TypeName for T {
    const PACKAGE: &'static str = super::msgs::PACKAGE;
    const NAME: &'static str = <T as super::RosMessage>::NAME;
}

/// `std_msgs/Header`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Header {
    /// Stamp.
    pub stamp: Time,
    /// Frame.
    pub frame_id: String,
}

/// `geometry_msgs/Point` (also used for Vector3's layout).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Point {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}

/// `geometry_msgs/Quaternion`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Quaternion {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
    /// w.
    pub w: f64,
}

impl Default for Quaternion {
    fn default() -> Self {
        Self { x: 0.0, y: 0.0, z: 0.0, w: 1.0 }
    }
}

/// `geometry_msgs/Pose`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Pose {
    /// Position.
    pub position: Point,
    /// Orientation.
    pub orientation: Quaternion,
}

/// `geometry_msgs/PoseStamped`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct PoseStamped {
    /// Header.
    pub header: Header,
    /// Pose.
    pub pose: Pose,
}

/// `std_msgs/ColorRGBA`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ColorRGBA {
    /// Red.
    pub r: f32,
    /// Green.
    pub g: f32,
    /// Blue.
    pub b: f32,
    /// Alpha.
    pub a: f32,
}

/// `sensor_msgs/CompressedImage`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct CompressedImage {
    /// Header.
    pub header: Header,
    /// Format.
    pub format: String,
    /// Bytes.
    pub data: Vec<u8>,
}

/// `visualization_msgs/UVCoordinate`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct UVCoordinate {
    /// u.
    pub u: f32,
    /// v.
    pub v: f32,
}

/// `visualization_msgs/MeshFile`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct MeshFile {
    /// Name.
    pub filename: String,
    /// Bytes.
    pub data: Vec<u8>,
}

/// `visualization_msgs/Marker` (Jazzy).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Marker {
    /// Header.
    pub header: Header,
    /// Namespace.
    pub ns: String,
    /// Id within the namespace.
    pub id: i32,
    /// Shape (3 cylinder, 6 cube list, 9 text, …).
    pub r#type: i32,
    /// 0 add.
    pub action: i32,
    /// Pose.
    pub pose: Pose,
    /// Scale (a Vector3).
    pub scale: Point,
    /// Colour.
    pub color: ColorRGBA,
    /// Lifetime (0 = forever).
    pub lifetime: Time,
    /// Frame locked.
    pub frame_locked: bool,
    /// Points of list markers.
    pub points: Vec<Point>,
    /// Per-point colours.
    pub colors: Vec<ColorRGBA>,
    /// Texture resource.
    pub texture_resource: String,
    /// Texture.
    pub texture: CompressedImage,
    /// Texture coordinates.
    pub uv_coordinates: Vec<UVCoordinate>,
    /// Text of text markers.
    pub text: String,
    /// Mesh resource.
    pub mesh_resource: String,
    /// Mesh file.
    pub mesh_file: MeshFile,
    /// Mesh materials.
    pub mesh_use_embedded_materials: bool,
}

/// `visualization_msgs/MarkerArray`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct MarkerArray {
    /// Markers.
    pub markers: Vec<Marker>,
}

/// `std_msgs/String`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct StdString {
    /// Text.
    pub data: String,
}

impl TypeName for StdString {
    const PACKAGE: &'static str = "std_msgs";
    const NAME: &'static str = "String";
}

impl TypeName for PoseStamped {
    const PACKAGE: &'static str = "geometry_msgs";
    const NAME: &'static str = "PoseStamped";
}

impl TypeName for MarkerArray {
    const PACKAGE: &'static str = "visualization_msgs";
    const NAME: &'static str = "MarkerArray";
}

/// `geometry_msgs/Twist`, as `teleop_twist_keyboard` publishes it on `cmd_vel`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Twist {
    /// Linear velocity (a Vector3).
    pub linear: Point,
    /// Angular velocity (a Vector3).
    pub angular: Point,
}

/// `sensor_msgs/Joy`, as the `joy` node publishes it on `joy`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Joy {
    /// Header.
    pub header: Header,
    /// Axes, each in [-1, 1].
    pub axes: Vec<f32>,
    /// Buttons, 1 when pressed.
    pub buttons: Vec<i32>,
}

impl TypeName for Twist {
    const PACKAGE: &'static str = "geometry_msgs";
    const NAME: &'static str = "Twist";
}

impl TypeName for Joy {
    const PACKAGE: &'static str = "sensor_msgs";
    const NAME: &'static str = "Joy";
}

/// Frame of the maze: x = column, y = −row (rows grow downwards), one unit per cell.
pub const MAZE_FRAME: &str = "maze";

/// The pose of a cell in [`MAZE_FRAME`].
pub fn cell_pose(row: usize, col: usize) -> Pose {
    Pose { position: Point { x: col as f64, y: -(row as f64), z: 0.0 }, orientation: Quaternion::default() }
}

/// An agent standing on `cell`, as the world publishes it on `agents/<seat>/pose`.
pub fn agent_pose(grid: &crate::maze::Grid, cell: crate::maze::Cell, stamp: Time) -> PoseStamped {
    let (row, col) = grid.coords(cell);
    PoseStamped { header: Header { stamp, frame_id: MAZE_FRAME.to_string() }, pose: cell_pose(row, col) }
}

/// Walls as a cube list, the buttons as cylinders, cell numbers as text.
pub fn maze_markers(maze: &crate::maze::Maze, stamp: Time) -> MarkerArray {
    let header = Header { stamp, frame_id: MAZE_FRAME.to_string() };
    let g = &maze.grid;
    let mut walls = Marker {
        header: header.clone(),
        ns: "walls".into(),
        r#type: 6,
        scale: Point { x: 1.0, y: 1.0, z: 0.3 },
        color: ColorRGBA { r: 0.2, g: 0.2, b: 0.2, a: 1.0 },
        ..Default::default()
    };
    for r in 0..g.n_rows() {
        for c in 0..g.n_cols() {
            let open = g.cells().any(|cell| g.coords(cell) == (r, c));
            if !open {
                walls.points.push(cell_pose(r, c).position);
            }
        }
    }
    let mut markers = vec![walls];
    for (i, (cell, color)) in [
        (maze.red, ColorRGBA { r: 0.85, g: 0.1, b: 0.1, a: 1.0 }),
        (maze.blue, ColorRGBA { r: 0.1, g: 0.3, b: 0.9, a: 1.0 }),
    ]
    .into_iter()
    .enumerate()
    {
        let (r, c) = g.coords(cell);
        markers.push(Marker {
            header: header.clone(),
            ns: "buttons".into(),
            id: i as i32,
            r#type: 3,
            pose: cell_pose(r, c),
            scale: Point { x: 0.6, y: 0.6, z: 0.1 },
            color,
            ..Default::default()
        });
    }
    for cell in g.cells() {
        let (r, c) = g.coords(cell);
        markers.push(Marker {
            header: header.clone(),
            ns: "cells".into(),
            id: cell.number() as i32,
            r#type: 9,
            pose: cell_pose(r, c),
            scale: Point { x: 0.0, y: 0.0, z: 0.25 },
            color: ColorRGBA { r: 1.0, g: 1.0, b: 1.0, a: 1.0 },
            text: cell.to_string(),
            ..Default::default()
        });
    }
    MarkerArray { markers }
}
