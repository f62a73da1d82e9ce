use interactive_inference::engine::*;
use interactive_inference::maze::*;
fn main() {
    let maze = Maze::paper();
    let plans = paper_plans();
    let b = [0.5, 0.0, 0.0, 0.5];
    for (seat, role, goal, belief, alpha) in [
        (Seat::White, Role::Follower, Goal::Blue, b, 64.0),
        (Seat::White, Role::Leader, Goal::Red, [0.0, 0.0, 0.5, 0.5], 64.0),
    ] {
        let (own, other) = (maze.grid.cell(19).unwrap(), maze.grid.cell(3).unwrap());
        let am = build_agent_model(
            &maze,
            &AgentBuild {
                seat,
                role,
                goal,
                build_belief: &belief,
                prior_belief: &belief,
                own_start: own,
                other_start: other,
                precision: PrecisionParams::reference(alpha),
                plans: &plans,
            },
            &ModelVariant::default(),
        )
        .unwrap();
        let mut ws = Workspace::default();
        let input =
            StepInput { t: 0, observations: &[0, 0, 0, 0], process_state: &[18, 0, 2], previous: None, history: &[] };
        let d = decide(&am.model, &input, &mut ws);
        for (k, v) in d.values.iter().enumerate() {
            print!("{}:{:.3} ", k + 1, v.g);
        }
        println!("\nW={} pi5={} pi21={}", d.precision, d.pi[4], d.pi[20]);
        let t0 = std::time::Instant::now();
        for _ in 0..1000 {
            std::hint::black_box(decide(&am.model, &input, &mut ws));
        }
        println!("decide: {:?}", t0.elapsed() / 1000);
    }
}
