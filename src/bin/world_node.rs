//! `world_node`: the maze world over ROS 2 (`--ros-args --params-file config/X.yaml [-p out:=DIR]`).

/// The package's programs allocate through mimalloc (decision 0028).
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> std::process::ExitCode {
    interactive_inference::nodes::node_main("world_node", interactive_inference::nodes::world::run)
}
