//! The built A, B, ln C and D match the tensors dumped from the authors' code.

mod common;

use interactive_inference::engine::PrecisionParams;
use interactive_inference::maze::{
    build_agent_model, paper_plans, AgentBuild, CueKind, Goal, Maze, ModelVariant, Role, Seat,
};
use serde_json::Value;

fn arr(v: &Value) -> &Vec<Value> {
    v.as_array().expect("array")
}
fn num(v: &Value) -> f64 {
    v.as_f64().expect("number")
}

fn check(name: &str, no_clue: bool) {
    let text = std::fs::read_to_string(common::fixture(name)).expect("fixture");
    let m: Value = serde_json::from_str(&text).expect("json");
    let seat = if m["agent"] == 1 { Seat::White } else { Seat::Grey };
    let role = if m["role"] == 1 { Role::Leader } else { Role::Follower };
    let goal = if m["square"] == 1 { Goal::Blue } else { Goal::Red };
    let cb: Vec<f64> = arr(&m["build_CB"]).iter().map(num).collect();
    let maze = Maze::paper();
    let plans = paper_plans();
    let (w, g) = (maze.grid.cell(19).unwrap(), maze.grid.cell(3).unwrap());
    let (own, other) = if seat == Seat::White { (w, g) } else { (g, w) };
    let mut variant = ModelVariant::default();
    if no_clue {
        variant.a3 = CueKind::Uniform;
    }
    let alpha = if seat == Seat::White { 64.0 } else { 128.0 };
    let built = build_agent_model(
        &maze,
        &AgentBuild {
            seat,
            role,
            goal,
            build_belief: &cb,
            prior_belief: &cb,
            own_start: own,
            other_start: other,
            precision: PrecisionParams::reference(alpha),
            plans: &plans,
        },
        &variant,
    )
    .expect("model builds");
    let mut worst = 0.0f64;
    let mut compared = 0usize;
    for (gi, a) in arr(&m["A"]).iter().enumerate() {
        let lik = &built.model.likelihoods()[gi];
        for (o, by_s1) in arr(a).iter().enumerate() {
            for (s1, by_c) in arr(by_s1).iter().enumerate() {
                for (c, by_s3) in arr(by_c).iter().enumerate() {
                    for (s3, v) in arr(by_s3).iter().enumerate() {
                        let ours = lik.prob(o, &[s1, c, s3]);
                        let theirs = num(v);
                        assert!(
                            common::close(ours, theirs, 1e-12, 1e-15),
                            "{name}: A{} [{o},{s1},{c},{s3}]: {ours} vs {theirs}",
                            gi + 1
                        );
                        worst = worst.max((ours - theirs).abs());
                        compared += 1;
                    }
                }
            }
        }
    }
    assert_eq!(compared, 21 * 1764 * 2 + 4 * 1764 + 3 * 1764);
    for (gi, c) in arr(&m["lnC"]).iter().enumerate() {
        for (o, v) in arr(c).iter().enumerate() {
            assert!(common::close(built.model.ln_preferences()[gi][o], num(v), 1e-12, 1e-12), "{name}: lnC{}", gi + 1);
        }
    }
    for (f, d) in arr(&m["D"]).iter().enumerate() {
        for (i, v) in arr(d).iter().enumerate() {
            assert!(common::close(built.priors[f][i], num(v), 1e-12, 1e-18), "{name}: D{}", f + 1);
            assert!(
                common::close(built.model.ln_priors()[f][i], num(&m["lnD"][f][i]), 1e-12, 1e-12),
                "{name}: lnD{}",
                f + 1
            );
        }
    }
    if let Some(b) = m.get("B").filter(|b| !b.is_null()) {
        for (f, bf) in arr(b).iter().enumerate() {
            let t = &built.model.transitions()[f];
            let n = t.size();
            let mut col = vec![0.0; n];
            for u in 0..25 {
                for from in 0..n {
                    t.column(u, from, &mut col);
                    for to in 0..n {
                        let theirs = num(&bf[to][from][u]);
                        assert!(common::close(col[to], theirs, 1e-12, 1e-18), "{name}: B{} u={u} {to}<-{from}", f + 1);
                    }
                }
            }
        }
    }
    eprintln!("{name}: {compared} A entries, worst abs diff {worst:e}");
}

#[test]
fn follower_models_match_the_authors_tensors() {
    check("model_FF_agent1_trial1.json", false);
    check("model_FF_agent2_trial1.json", false);
}

#[test]
fn leader_and_follower_models_of_sim2_match() {
    check("model_LF_RED_agent1_trial1.json", false);
    check("model_LF_RED_agent2_trial1.json", false);
}

#[test]
fn uniform_cue_model_matches() {
    check("model_RL_agent1_trial1.json", true);
}
