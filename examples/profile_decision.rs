//! The hot loop of the engine for profilers: the Sim 2 leader's first decision (25 plans × 9
//! steps, the most expensive one of a trial), repeated N times (default 2000).
//!
//! ```sh
//! cargo build --release --example profile_decision
//! valgrind --tool=callgrind target/release/examples/profile_decision 200   # instructions per decision
//! perf record target/release/examples/profile_decision 20000               # where the time goes
//! ```
//!
//! Use the benchmarks (`cargo bench --bench engine`) for timings.

use interactive_inference::engine::{decide, PrecisionParams, StepInput, Workspace};
use interactive_inference::maze::{build_agent_model, paper_plans, AgentBuild, Goal, Maze, ModelVariant, Role, Seat};
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let maze = Maze::paper();
    let plans = paper_plans();
    let b = [0.0, 0.0, 0.5, 0.5];
    let am = build_agent_model(
        &maze,
        &AgentBuild {
            seat: Seat::White,
            role: Role::Leader,
            goal: Goal::Red,
            build_belief: &b,
            prior_belief: &b,
            own_start: maze.grid.cell(19).ok_or("no cell 19")?,
            other_start: maze.grid.cell(3).ok_or("no cell 3")?,
            precision: PrecisionParams::reference(64.0),
            plans: &plans,
        },
        &ModelVariant::default(),
    )?;
    let mut ws = Workspace::default();
    let input =
        StepInput { t: 0, observations: &[0, 0, 0, 0], process_state: &[18, 3, 2], previous: None, history: &[] };
    let n: usize = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(2000);
    for _ in 0..n {
        std::hint::black_box(decide(&am.model, &input, &mut ws));
    }
    Ok(())
}
