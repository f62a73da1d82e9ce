//! `agent_node`: one active-inference agent over ROS 2
//! (`--ros-args --params-file config/X.yaml -p seat:=white|grey`).

/// The package's programs allocate through mimalloc (decision 0028).
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> std::process::ExitCode {
    interactive_inference::nodes::node_main("agent_node", interactive_inference::nodes::agent::run)
}
