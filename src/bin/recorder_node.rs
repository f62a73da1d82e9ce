//! `recorder_node`: records the interaction topics into a rosbag2 bag
//! (`--ros-args --params-file config/X.yaml -p out:=DIR`).

fn main() -> std::process::ExitCode {
    interactive_inference::nodes::node_main("recorder_node", interactive_inference::nodes::recorder::run)
}
