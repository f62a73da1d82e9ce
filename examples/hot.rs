use interactive_inference::engine::*;
use interactive_inference::maze::*;
fn main() {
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
            own_start: maze.grid.cell(19).unwrap(),
            other_start: maze.grid.cell(3).unwrap(),
            precision: PrecisionParams::reference(64.0),
            plans: &plans,
        },
        &ModelVariant::default(),
    )
    .unwrap();
    let mut ws = Workspace::default();
    let input =
        StepInput { t: 0, observations: &[0, 0, 0, 0], process_state: &[18, 3, 2], previous: None, history: &[] };
    let n: usize = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(2000);
    for _ in 0..n {
        std::hint::black_box(decide(&am.model, &input, &mut ws));
    }
}
