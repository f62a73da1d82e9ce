//! The mean-field likelihood of a recorded seat (decision 0029): the deterministic agent whose
//! private draws are replaced by their distributions, simulated as a participant and fitted.

mod common;

use interactive_inference::dyad::{Experiment, SeededDraws, Stream};
use interactive_inference::engine::{
    estimate_states, estimate_states_with_evidence, log_likelihood_at, Beliefs, StepInput,
};
use interactive_inference::fit::{
    fit, mean_field_likelihood, session_likelihood, simulated_mean_field_record, simulated_mean_field_session,
    table_memos, FilterSettings, FitParam, FitSpec, LikelihoodMethod,
};
use interactive_inference::maze::{build_agent_model, Goal, Seat};
use interactive_inference::protocol::{AgentReply, AgentSeat, SeatInput};
use std::process::Command;

fn experiment(name: &str, white_alpha: f64, trials: usize) -> Experiment {
    let mut exp = interactive_inference::config::load(&common::config(name)).unwrap().experiment;
    exp.agents[Seat::White.index()].precision.alpha = white_alpha;
    exp.trials = trials;
    exp
}

const MEAN_FIELD: FilterSettings =
    FilterSettings { particles: 2, islands: 2, seed: 1, lapse: 0.01, method: LikelihoodMethod::MeanField };

/// Eq. 3a with a given evidence is the engine's state estimate when that evidence is the
/// reference's own log likelihood at the process states: the same bits.
#[test]
fn estimating_states_with_the_references_evidence_gives_the_references_posterior() {
    let exp = experiment("sim2_leader_red.yaml", 64.0, 1);
    let b = [0.0, 0.0, 0.5, 0.5];
    let build = exp.agent_build(Seat::White, Goal::Red, &b, &b);
    let model = build_agent_model(&exp.maze, &build, &exp.variant).unwrap().model;
    let previous: Beliefs = model.factor_sizes().iter().map(|&n| vec![1.0 / n as f64; n]).collect();
    let (state, observations) = ([17, 3, 4], [17, 5, 2, 1]);
    let history = [3];
    let input = StepInput {
        t: 1,
        observations: &observations,
        process_state: &state,
        previous: Some(&previous),
        history: &history,
    };
    let evidence: Beliefs = model
        .factor_sizes()
        .iter()
        .enumerate()
        .map(|(f, &n)| {
            (0..n)
                .map(|j| {
                    let mut s = state;
                    s[f] = j;
                    log_likelihood_at(&model, &observations, &s)
                })
                .collect()
        })
        .collect();
    let bits = |b: &Beliefs| b.iter().flatten().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&estimate_states_with_evidence(&model, &input, &evidence)), bits(&estimate_states(&model, &input)));
    // At a trial's first step the posterior is the prior, whatever the evidence.
    let first = StepInput { t: 0, previous: None, history: &[], ..input };
    assert_eq!(bits(&estimate_states_with_evidence(&model, &first, &evidence)), bits(&estimate_states(&model, &first)));
}

/// The likelihood and the simulated participant are one model: for a leader (whose model
/// draws nothing but its moves) the likelihood of a simulated session without a lapse is the
/// probability the agent gave the moves it drew, for both goals and two precisions; it is
/// deterministic and scores every move.
#[test]
fn the_mean_field_likelihood_of_its_own_leader_is_the_probability_of_the_moves_it_drew() {
    for (name, alpha) in [("sim2_leader_red.yaml", 16.0), ("sim2_leader_blue.yaml", 256.0)] {
        let exp = experiment(name, alpha, 12);
        let (record, drawn) = simulated_mean_field_session(&exp, 1, Seat::White).unwrap();
        assert!(record.n_moves() > 40, "{name}: {} moves", record.n_moves());
        let ll = mean_field_likelihood(&exp, &record, 0.0, &table_memos()).unwrap();
        assert_eq!(ll.moves.len(), record.n_moves());
        assert!((ll.log_likelihood - drawn).abs() < 1e-9, "{name}: likelihood {} vs drawn {drawn}", ll.log_likelihood);
        assert_eq!(ll.std_error, 0.0);
        assert_eq!(mean_field_likelihood(&exp, &record, 0.0, &table_memos()).unwrap(), ll, "deterministic");
        // Through the fit's entry point with a lapse: each move (1 − ε)p + ε/5.
        let lapsed = session_likelihood(&exp, &record, &MEAN_FIELD).unwrap();
        for (a, b) in lapsed.moves.iter().zip(&ll.moves) {
            assert!((a.p_move - (0.99 * b.p_move + 0.002)).abs() < 1e-12, "{}", a.key);
        }
    }
}

/// For a follower the mean-field agent is close to the reference agent: on a session of the
/// reference follower (Sim 1), its log-likelihood is within half a nat of a 512-particle filter's
/// (measured: decision 0029), with its goal and reset branches.
#[test]
fn for_a_follower_the_mean_field_likelihood_is_close_to_the_reference_one() {
    let exp = experiment("sim1_leaderless.yaml", 64.0, 30);
    for seat in Seat::BOTH {
        let record = interactive_inference::fit::simulated_record(&exp, 1, seat).unwrap();
        let mf = session_likelihood(&exp, &record, &MEAN_FIELD).unwrap();
        let pf = FilterSettings { particles: 512, islands: 8, ..FilterSettings::default() };
        let pf = session_likelihood(&exp, &record, &pf).unwrap();
        eprintln!(
            "{seat}: mean-field {:.3}, particle filter {:.3} ± {:.3}",
            mf.log_likelihood, pf.log_likelihood, pf.std_error
        );
        assert_eq!(mf.moves.len(), pf.moves.len());
        assert!((mf.log_likelihood - pf.log_likelihood).abs() < 0.5, "{seat}");
    }
}

/// A fit with the mean-field likelihood of a mean-field participant recovers its α inside the
/// 95% interval at two distant values.
#[test]
fn a_mean_field_fit_recovers_alpha_inside_its_interval_at_two_distant_values() {
    for (alpha, seed) in [(16.0, 3), (256.0, 4)] {
        let mut simulated = experiment("sim2_leader_red.yaml", alpha, 30);
        simulated.seed = seed;
        let record = simulated_mean_field_record(&simulated, 1, Seat::White).unwrap();
        let fitted_exp = experiment("sim2_leader_red.yaml", 64.0, 30);
        let spec = FitSpec { params: vec![FitParam::Alpha], grid_points: 25, settings: MEAN_FIELD };
        let f = fit(&fitted_exp, &record, &spec).unwrap();
        let e = &f.estimates[0];
        assert!(e.ci95.0 < alpha && alpha < e.ci95.1, "α = {alpha}: {} (95% {:?})", e.estimate, e.ci95);
    }
}

/// The simulated participant is the mean-field agent in the fitted seat and the reference
/// agent in the other: the partner's replies are the ones a reference agent gives to the
/// states it saw.
#[test]
fn the_simulated_participants_partner_is_the_reference_agent() {
    let exp = experiment("sim2_leader_red.yaml", 64.0, 6);
    let record = simulated_mean_field_record(&exp, 1, Seat::White).unwrap();
    let mut grey = AgentSeat::new(&exp, Seat::Grey, (1, 1), SeededDraws::new(exp.seed, Stream::Seat(Seat::Grey)));
    for trial in &record.trials {
        for (i, state) in trial.states.iter().enumerate() {
            let replies = grey.on_input(SeatInput::State(state.clone())).unwrap();
            let Some(AgentReply::Act { action, .. }) = replies.into_iter().next() else { panic!("no reply") };
            if let Some(next) = trial.states.get(i + 1) {
                assert_eq!(next.last_moves[Seat::Grey.index()], Some(action.r#move), "{}", state.key);
            }
        }
        grey.on_input(SeatInput::End(trial.end.clone())).unwrap();
    }
}

/// `fit --likelihood mean-field` on a simulated bag: fit.json names the method, the error is 0;
/// a wrong method and an unsupported variant are refused with the argument named.
#[test]
fn the_fit_command_takes_the_mean_field_likelihood() {
    let dir = std::env::temp_dir().join(format!("ii-fit-mf-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let bin = || Command::new(env!("CARGO_BIN_EXE_interactive_inference"));
    let mut sim = bin();
    sim.args(["simulate", "--runs", "1", "--trials", "6", "--config"]).arg(common::config("sim2_leader_red.yaml"));
    assert!(sim.arg("--out").arg(dir.join("sim")).arg("--bag").arg(dir.join("bag")).status().unwrap().success());
    let run = |method: &str| {
        bin()
            .arg("fit")
            .arg(dir.join("bag"))
            .args(["--seat", "white", "--likelihood", method, "--out"])
            .arg(dir.join("fit"))
            .output()
            .unwrap()
    };
    let bad = run("exact");
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--likelihood"), "{}", String::from_utf8_lossy(&bad.stderr));
    // A conditioning the mean-field agent does not support is refused, named with its value.
    let o = bin()
        .arg("fit")
        .arg(dir.join("bag"))
        .args([
            "--seat",
            "white",
            "--likelihood",
            "mean-field",
            "--variant",
            "likelihood_conditioning=posterior_mean_field",
        ])
        .arg("--out")
        .arg(dir.join("refused"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("likelihood_conditioning = posterior_mean_field"), "{err}");
    assert!(!dir.join("refused").exists(), "nothing written for a refused fit");
    assert!(run("mean-field").status.success());
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("fit").join("fit.json")).unwrap()).unwrap();
    assert_eq!(v["model"]["likelihood_method"], "mean-field");
    assert_eq!(v["log_likelihood_se"], 0.0);
    assert!(v["params"]["alpha"]["estimate"].as_f64().unwrap() > 0.0);
    let _ = std::fs::remove_dir_all(&dir);
}

/// A record that lacks what the agent needs (the partner's move, its observed cell) is an error
/// naming the step, never a panic or a silent default.
#[test]
fn a_record_missing_a_move_or_a_cell_is_refused_with_the_step_named() {
    let exp = experiment("sim2_leader_red.yaml", 64.0, 2);
    let record = interactive_inference::fit::simulated_record(&exp, 1, Seat::White).unwrap();
    let mut no_move = record.clone();
    no_move.trials[0].states[1].last_moves.clear();
    let mut no_cell = record.clone();
    no_cell.trials[1].states[2].observed.truncate(1);
    for (broken, says) in [(no_move, "run 1 trial 1 step 2"), (no_cell, "run 1 trial 2 step 3")] {
        let err = mean_field_likelihood(&exp, &broken, 0.01, &table_memos()).unwrap_err().to_string();
        assert!(err.contains(says), "{err}");
    }
}
