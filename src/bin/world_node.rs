//! `world_node`: the maze world over ROS 2 (`--ros-args --params-file config/X.yaml [-p out:=DIR]`).
use std::process::ExitCode;

fn main() -> ExitCode {
    interactive_inference::nodes::rosout::init("info,rustdds=error,ros2_client=warn");
    let result = interactive_inference::ros_args::parse(std::env::args().skip(1))
        .map_err(|e| interactive_inference::error::NodeError::Setup(e))
        .and_then(|a| interactive_inference::nodes::world::run(&a));
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("world_node: {e}");
            ExitCode::from(2)
        }
    }
}
