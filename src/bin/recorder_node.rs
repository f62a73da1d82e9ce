//! `recorder_node`: records the interaction topics into a rosbag2 bag
//! (`--ros-args --params-file config/X.yaml -p out:=DIR`).
use std::process::ExitCode;

fn main() -> ExitCode {
    interactive_inference::nodes::rosout::init("info,rustdds=error,ros2_client=warn");
    let result = interactive_inference::ros_args::parse(std::env::args().skip(1))
        .map_err(interactive_inference::error::NodeError::Setup)
        .and_then(|a| interactive_inference::nodes::recorder::run(&a));
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("recorder_node: {e}");
            ExitCode::from(2)
        }
    }
}
