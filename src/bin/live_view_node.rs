//! `live_view_node`: the experimenter's live view, a Foxglove WebSocket server of every
//! interaction topic (`--ros-args --params-file config/X.yaml [-p port:=8765]`).

/// The package's programs allocate through mimalloc (decision 0028).
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> std::process::ExitCode {
    interactive_inference::nodes::node_main("live_view_node", interactive_inference::nodes::live_view::run)
}
