use interactive_inference::engine::*;
use interactive_inference::maze::*;
use std::hint::black_box;
fn main() {
    let maze = Maze::paper();
    let plans = paper_plans();
    let b = [0.5, 0.0, 0.0, 0.5];
    let am = build_agent_model(
        &maze,
        &AgentBuild {
            seat: Seat::White,
            role: Role::Follower,
            goal: Goal::Blue,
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
    let x1: Vec<f64> = (0..21).map(|i| if i == 18 { 0.99999 } else { 1e-6 }).collect();
    let x2 = vec![0.5, 1e-7, 1e-7, 0.5];
    let x3: Vec<f64> = (0..21).map(|i| if i == 2 { 0.99999 } else { 1e-6 }).collect();
    let x: [&[f64]; 3] = [&x1, &x2, &x3];
    for (g, a) in am.model.likelihoods().iter().enumerate() {
        let mut q = vec![0.0; a.n_outcomes()];
        let n = 200000;
        let t0 = std::time::Instant::now();
        for _ in 0..n {
            black_box(a.predict(black_box(&x), &mut q));
        }
        println!("A{} predict: {:?}", g + 1, t0.elapsed() / n);
    }
    let v: Vec<f64> = (0..1000).map(|i| 1e-7 + i as f64 * 1e-3).collect();
    let t0 = std::time::Instant::now();
    let mut s = 0.0;
    for _ in 0..1000 {
        for &y in &v {
            s += black_box(y).ln();
        }
    }
    println!("ln: {:?} ({s})", t0.elapsed() / 1_000_000);
}
