//! `recorder_node`: records the interaction topics into a rosbag2 bag
//! (`--ros-args --params-file config/X.yaml -p out:=DIR`).

/// The package's programs allocate through mimalloc (decision 0028).
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> std::process::ExitCode {
    interactive_inference::nodes::node_main("recorder_node", interactive_inference::nodes::recorder::run)
}
