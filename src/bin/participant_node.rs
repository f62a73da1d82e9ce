//! `participant_node`: a person's seat as a web page over ROS 2
//! (`--ros-args --params-file config/X.yaml -p seat:=white [-p http_port:=8080]`).

/// The package's programs allocate through mimalloc (decision 0028).
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> std::process::ExitCode {
    interactive_inference::nodes::node_main("participant_node", interactive_inference::nodes::participant::run)
}
