//! Criterion benchmarks: (a) one agent decision at trial 1 step 1 and at a mid-trial step,
//! (b) one whole trial of the dyad. Run with `cargo bench --bench engine`.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use interactive_inference::analysis::first_step;
use interactive_inference::config;
use interactive_inference::dyad::SeededDraws;
use interactive_inference::engine::{decide, StepInput, Workspace};
use interactive_inference::maze::{build_agent_model, AgentBuild, Seat};
use interactive_inference::protocol::run_trials;
use std::path::PathBuf;

/// Allocates through mimalloc, as the package's programs do (decision 0028).
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn experiment(name: &str) -> interactive_inference::dyad::Experiment {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("config").join(name);
    config::load(&path).expect("config").experiment
}

fn decisions(c: &mut Criterion) {
    let exp = experiment("sim2_leader_red.yaml");
    let setup = exp.agent(Seat::White);
    let belief = setup.initial_belief;
    let model = build_agent_model(
        &exp.maze,
        &AgentBuild {
            seat: Seat::White,
            role: setup.role,
            goal: exp.leader_goal(),
            build_belief: &belief,
            prior_belief: &belief,
            own_start: setup.start,
            other_start: exp.agent(Seat::Grey).start,
            precision: setup.precision,
            plans: &exp.plans,
        },
        &exp.variant,
    )
    .expect("model");
    let mut ws = Workspace::default();
    let state = [setup.start.index(), model.true_context.index(), exp.agent(Seat::Grey).start.index()];
    let first = StepInput { t: 0, observations: &[0; 4], process_state: &state, previous: None, history: &[] };
    c.bench_function("decision/sim2_leader/trial1_step1", |b| {
        b.iter(|| decide(&model.model, black_box(&first), &mut ws))
    });
    // A mid-trial step (t = 3) of a seeded trial of the same experiment: the leader is on
    // its long route with one or more plans still allowed.
    let mut one = exp.clone();
    one.trials = 1;
    let records = run_trials(&one, 1, |s| SeededDraws::new(100, s)).expect("trial");
    let steps = &records[0].play.steps[0];
    let t = 2.min(steps.len() - 1);
    let history: Vec<usize> = (1..=t).map(|i| steps[i].prev_corrected.unwrap_or(24)).collect();
    let mid = StepInput {
        t,
        observations: &steps[t].observations,
        process_state: &steps[t].state,
        previous: Some(&steps[t - 1].decision.posterior),
        history: &history,
    };
    let allowed = decide(&model.model, &mid, &mut ws).allowed.len();
    c.bench_function(&format!("decision/sim2_leader/trial1_step{}_{allowed}_allowed", t + 1), |b| {
        b.iter(|| decide(&model.model, black_box(&mid), &mut ws))
    });
    let _ = first_step(&exp, Seat::White, None, None);
}

fn trials(c: &mut Criterion) {
    for name in ["sim1_leaderless.yaml", "sim2_leader_red.yaml"] {
        let mut exp = experiment(name);
        exp.trials = 1;
        let mut run = 0u64;
        c.bench_function(&format!("trial/{}", name.trim_end_matches(".yaml")), |b| {
            b.iter(|| {
                run += 1;
                run_trials(&exp, run as usize, |s| SeededDraws::new(7, s)).expect("trial")
            })
        });
    }
}

criterion_group!(benches, decisions, trials);
criterion_main!(benches);
