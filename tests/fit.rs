//! Fits of the model to a recorded seat (issue 12, decision 0025): the per-move likelihood,
//! its Monte-Carlo error, estimates and intervals, and a walker that is not the model.

mod common;

use interactive_inference::dyad::{AgentMemos, Experiment, SeededDraws, Stream, TableMemos};
use interactive_inference::fit::{
    fit, session_likelihood, session_likelihood_sharing, table_memos, FilterSettings, FitParam, FitSpec, RecordedTrial,
    SeatRecord,
};
use interactive_inference::maze::{Move, Seat};
use interactive_inference::protocol::{
    AgentReply, AgentSeat, Origin, SeatAction, SeatInput, WorldMachine, WorldOutput,
};
use rand::{Rng, SeedableRng};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_interactive_inference"))
}

/// `simulate --runs 1` of `config` into `dir/sim`, with its bag in `dir/bag`.
fn simulate_bag(dir: &Path, config: &Path, extra: &[&str]) {
    let mut sim = bin();
    sim.args(["simulate", "--runs", "1", "--config"]).arg(config).args(extra);
    assert!(sim.arg("--out").arg(dir.join("sim")).arg("--bag").arg(dir.join("bag")).status().unwrap().success());
}

fn experiment(name: &str, white_alpha: f64) -> Experiment {
    let mut exp = interactive_inference::config::load(&common::config(name)).unwrap().experiment;
    exp.agents[Seat::White.index()].precision.alpha = white_alpha;
    exp
}

/// One run of `exp` played offline: grey is the model agent; white is the model agent, or a
/// walker that picks one of the five moves uniformly at each step. Returns white's record.
fn play(exp: &Experiment, seed: u64, walker: bool) -> SeatRecord {
    let (mut world, mut state) = WorldMachine::new(exp, (1, 1), SeededDraws::new(seed, Stream::World)).unwrap();
    let seat = |s: Seat| AgentSeat::new(exp, s, (1, 1), SeededDraws::new(seed, Stream::Seat(s)));
    let (mut white, mut grey) = (seat(Seat::White), seat(Seat::Grey));
    let mut walk = rand_chacha::ChaCha20Rng::seed_from_u64(seed ^ 0x5eed);
    let (mut trials, mut states, mut moves) = (Vec::new(), Vec::new(), BTreeMap::new());
    loop {
        states.push(state.clone());
        let mut actions = Vec::new();
        for agent in [&mut white, &mut grey] {
            if walker && agent.seat() == Seat::White {
                continue;
            }
            for reply in agent.on_input(SeatInput::State(state.clone())).unwrap() {
                if let AgentReply::Act { action, .. } = reply {
                    actions.push(action);
                }
            }
        }
        if walker {
            let m = Move::ALL[walk.random_range(0..5)];
            actions.push(SeatAction { seat: Seat::White, key: state.key, r#move: m, predicted_other: None });
        }
        for a in &actions {
            world.on_action(a, Origin::LOCAL).unwrap();
            if a.seat == Seat::White {
                moves.insert(a.key.step, a.r#move);
            }
        }
        let next = match world.advance().unwrap() {
            WorldOutput::Step(next) => Some(next),
            WorldOutput::TrialOver { end, next, .. } => {
                for agent in [&mut white, &mut grey] {
                    agent.on_input(SeatInput::End(end.clone())).unwrap();
                }
                let (states, moves) = (std::mem::take(&mut states), std::mem::take(&mut moves));
                trials.push(RecordedTrial { key: end.key, states, end, moves });
                next
            }
        };
        match next {
            Some(next) => state = next,
            None => return SeatRecord::new(Seat::White, trials),
        }
    }
}

fn settings(particles: usize, islands: usize, seed: u64) -> FilterSettings {
    FilterSettings { particles, islands, seed, lapse: 0.01, ..FilterSettings::default() }
}

/// The estimate is a particle filter's: for a 12-trial session the estimates of many small
/// filters agree with one large filter, and the spread of their log-likelihoods is what each
/// reports as its standard error (within the error of a standard deviation from 16 values).
#[test]
fn the_likelihood_estimate_agrees_with_a_large_filter_and_its_error_is_calibrated() {
    let mut exp = experiment("sim1_leaderless.yaml", 64.0);
    exp.trials = 12;
    let record = play(&exp, 3, false);
    assert!(record.n_moves() > 20, "{} moves", record.n_moves());
    let reference = session_likelihood(&exp, &record, &settings(1024, 32, 99)).unwrap();
    let small: Vec<_> = (1..=16).map(|s| session_likelihood(&exp, &record, &settings(32, 4, s)).unwrap()).collect();
    let lls: Vec<f64> = small.iter().map(|l| l.log_likelihood).collect();
    let mean = lls.iter().sum::<f64>() / lls.len() as f64;
    let sd = (lls.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (lls.len() - 1) as f64).sqrt();
    let reported = small.iter().map(|l| l.std_error).sum::<f64>() / small.len() as f64;
    eprintln!(
        "reference {:.4} ± {:.4}; 16 small filters: mean {mean:.4}, sd {sd:.4}, reported {reported:.4}",
        reference.log_likelihood, reference.std_error
    );
    assert!(reported.is_finite() && reported > 0.0, "reported SE {reported}");
    assert!(sd / reported > 0.4 && sd / reported < 2.5, "spread {sd} vs reported {reported}");
    // The log of an unbiased estimate is biased down by about var/2; allow for it.
    let tolerance = 4.0 * sd / (lls.len() as f64).sqrt() + sd * sd + 4.0 * reference.std_error;
    assert!(
        (mean - reference.log_likelihood).abs() < tolerance,
        "{mean} vs {} ± {tolerance}",
        reference.log_likelihood
    );
    // The same seed gives the same estimate, whatever the threads did.
    assert_eq!(session_likelihood(&exp, &record, &settings(32, 4, 1)).unwrap(), small[0]);
}

/// The likelihoods of one fit share models and policy values (decision 0026): a likelihood
/// computed with memos that likelihoods at other values of every fitted parameter filled
/// (α, β, λ, η, the lapse), in both seats of both simulations, equals the one computed alone,
/// and the memos were used.
#[test]
fn a_likelihood_sharing_a_fits_memos_equals_the_one_computed_alone() {
    for name in ["sim1_leaderless.yaml", "sim2_leader_red.yaml"] {
        let mut exp = experiment(name, 64.0);
        exp.trials = 8;
        for seat in Seat::BOTH {
            let record = interactive_inference::fit::simulated_record(&exp, 1, seat).unwrap();
            let at = settings(16, 4, 5);
            let alone = session_likelihood(&exp, &record, &at).unwrap();
            let tables = table_memos();
            let mut other = exp.clone();
            let mut other_at = at;
            for (p, x) in [(FitParam::Alpha, 9.0), (FitParam::Beta, 1.0), (FitParam::Lambda, 0.6), (FitParam::Eta, 3.0)]
            {
                p.set(&mut other, seat, &mut other_at, x);
            }
            other_at.lapse = 0.2;
            session_likelihood_sharing(&other, &record, &other_at, &tables).unwrap();
            let (filled_values, filled_models) = (tables.values.counts(), tables.models.counts());
            let shared = session_likelihood_sharing(&exp, &record, &at, &tables).unwrap();
            assert_eq!(shared, alone, "{name} {seat}");
            let hits = |now: (usize, usize), before: (usize, usize)| now.0 - before.0;
            assert!(hits(tables.values.counts(), filled_values) > 0, "{name} {seat}: no policy values shared");
            assert!(hits(tables.models.counts(), filled_models) > 0, "{name} {seat}: no model shared");
        }
    }
}

/// The model explains its own agent's moves far better than a walker's: the walker's moves
/// are even less likely under the fitted model than under a uniform guess, the agent's far
/// more, and the fitted criteria say so.
#[test]
fn a_random_walker_fits_worse_than_the_agent() {
    let exp = experiment("sim2_leader_red.yaml", 64.0);
    let spec = FitSpec { params: vec![FitParam::Alpha], grid_points: 9, settings: settings(16, 4, 1) };
    let agent = fit(&exp, &play(&exp, 21, false), &spec).unwrap();
    let walker = fit(&exp, &play(&exp, 21, true), &spec).unwrap();
    let per_move = |f: &interactive_inference::fit::Fit| f.best.log_likelihood / f.n_moves as f64;
    let uniform = (0.2f64).ln();
    assert!(per_move(&agent) > -0.5, "agent: {} per move", per_move(&agent));
    assert!(per_move(&walker) < uniform, "walker: {} per move, uniform {uniform}", per_move(&walker));
    assert!(agent.bic / (agent.n_moves as f64) < walker.bic / (walker.n_moves as f64));
}

fn config_with_white_alpha(alpha: f64, dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(common::config("sim2_leader_red.yaml")).unwrap();
    let changed = text.replacen("alpha: 64.0", &format!("alpha: {alpha:.1}"), 1);
    assert_ne!(changed, text);
    let path = dir.join("config.yaml");
    std::fs::write(&path, changed).unwrap();
    path
}

fn fit_json(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("fit.json")).unwrap()).unwrap()
}

/// `simulate --bag` and `fit` as a user runs them: a leader simulated with α = 16 and with
/// α = 256 is fitted inside its 95% interval each time, and the files hold what they promise.
#[test]
fn a_fit_of_a_simulated_bag_recovers_alpha_inside_its_interval_at_two_distant_values() {
    for (alpha, seed) in [(16.0, 12), (256.0, 7)] {
        let dir = std::env::temp_dir().join(format!("ii-fit-{alpha}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let cfg = config_with_white_alpha(alpha, &dir);
        simulate_bag(&dir, &cfg, &["--seed", &seed.to_string()]);
        let out = dir.join("fit");
        let status = bin().arg("fit").arg(dir.join("bag")).args(["--seat", "white", "--out"]).arg(&out).status();
        assert!(status.unwrap().success());
        let v = fit_json(&out);
        let (lo, hi) =
            (v["params"]["alpha"]["ci95"][0].as_f64().unwrap(), v["params"]["alpha"]["ci95"][1].as_f64().unwrap());
        let estimate = v["params"]["alpha"]["estimate"].as_f64().unwrap();
        assert!(lo < alpha && alpha < hi, "α = {alpha}: estimate {estimate}, 95% [{lo}, {hi}]");
        assert!(lo < estimate && estimate < hi);
        assert_eq!(v["seat"], "white");
        assert_eq!(v["role"], "leader");
        assert_eq!(v["model"]["seed"], 1);
        assert_eq!(v["fixed"]["beta"], 4.0);
        let moves = std::fs::read_to_string(out.join("moves.csv")).unwrap();
        let rows: Vec<&str> = moves.lines().skip(1).collect();
        assert_eq!(rows.len() as u64, v["n_moves"].as_u64().unwrap());
        let surprise: f64 = rows.iter().map(|r| r.split(',').nth(6).unwrap().parse::<f64>().unwrap()).sum();
        let ll = v["log_likelihood"].as_f64().unwrap();
        assert!((surprise + ll).abs() < 1e-3 * rows.len() as f64, "Σ surprise {surprise} vs log-likelihood {ll}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}

/// Bad arguments are refused with the argument named; a fit is reproducible from its seed.
#[test]
fn fit_arguments_are_checked_and_a_fit_is_reproducible() {
    let dir = std::env::temp_dir().join(format!("ii-fit-args-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    simulate_bag(&dir, &common::config("sim1_leaderless.yaml"), &["--trials", "4"]);
    let run = |extra: &[&str], out: &str| {
        bin()
            .arg("fit")
            .arg(dir.join("bag"))
            .args(["--seat", "grey", "--out"])
            .arg(dir.join(out))
            .args(extra)
            .output()
            .unwrap()
    };
    for (extra, says) in [
        (&["--params", "gamma"][..], "--params \"gamma\""),
        (&["--variant", "efe=none_at_all"][..], "--variant \"efe=none_at_all\""),
        (&["--variant", "nonsense=1"][..], "nonsense"),
        (&["--particles", "10"][..], "--particles 10"),
        (&["--lapse", "1.5"][..], "--lapse 1.5"),
    ] {
        let o = run(extra, "bad");
        assert_eq!(o.status.code(), Some(2), "{extra:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(says), "{extra:?}: {err}");
    }
    assert!(!dir.join("bad").exists(), "nothing is written for a refused fit");
    let args =
        ["--params", "alpha,lapse", "--grid", "5", "--particles", "8", "--islands", "2", "--variant", "efe=risk_only"];
    assert!(run(&args, "a").status.success());
    assert!(run(&args, "b").status.success());
    for file in ["fit.json", "moves.csv"] {
        let read = |d: &str| std::fs::read_to_string(dir.join(d).join(file)).unwrap();
        assert_eq!(read("a"), read("b"), "{file}");
    }
    let v = fit_json(&dir.join("a"));
    assert_eq!(v["model"]["variant"]["efe"], "risk_only");
    assert!(v["params"]["lapse"]["estimate"].as_f64().unwrap() > 0.0);
    // Two parameters: joint (Laplace) intervals, or the conditional ones when the Hessian
    // is not negative definite; either way each holds its estimate.
    let method = v["ci95_method"].as_str().unwrap();
    assert!(method.starts_with("Laplace") || method.contains("not negative definite"), "{method}");
    for p in ["alpha", "lapse"] {
        let e = &v["params"][p];
        let (lo, x, hi) =
            (e["ci95"][0].as_f64().unwrap(), e["estimate"].as_f64().unwrap(), e["ci95"][1].as_f64().unwrap());
        assert!(lo <= x && x <= hi, "{p}: {lo} {x} {hi}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A resampled particle is a copy of an agent where it is: fed the same inputs with the same
/// draws, the copy decides exactly as the original, in the middle of a trial and across the
/// between-trial update and the next model build.
#[test]
fn a_duplicated_agent_decides_as_the_original() {
    let exp = experiment("sim1_leaderless.yaml", 64.0);
    let record = play(&exp, 5, false);
    let inputs: Vec<SeatInput> = record.inputs().collect();
    let mut original = AgentSeat::new(&exp, Seat::White, (1, 1), SeededDraws::new(8, Stream::Seat(Seat::White)));
    // Split after step 2 of trial 6 (not a rebuild trial: its model came from trial 5).
    let at = inputs
        .iter()
        .position(|i| matches!(i, SeatInput::State(s) if s.key.trial.trial == 6 && s.key.step == 2))
        .expect("trial 6 has a step 2");
    let (before, after) = inputs.split_at(at + 1);
    for input in before {
        original.on_input(input.clone()).unwrap();
    }
    let mut copy = original.duplicate(original.draws().clone());
    let view = |replies: Vec<AgentReply>| format!("{replies:?}");
    for input in after {
        assert_eq!(view(copy.on_input(input.clone()).unwrap()), view(original.on_input(input.clone()).unwrap()));
    }
}

/// Particles share their models and decisions through a memo (decision 0026): agents that
/// build and decide through one memo, in both seats of both simulations, across the rebuilds
/// and the follower's goal draws of 30 trials, reply exactly as an agent computing everything
/// itself, and the memo was used (the second agent takes what the first computed).
#[test]
fn agents_sharing_a_memo_reply_as_an_agent_computing_everything() {
    for name in ["sim1_leaderless.yaml", "sim2_leader_red.yaml"] {
        let exp = experiment(name, 64.0);
        for seat in Seat::BOTH {
            let record = interactive_inference::fit::simulated_record(&exp, 1, seat).unwrap();
            let tables = std::sync::Arc::new(TableMemos::new(1 << 12, 1 << 15));
            let memos = std::sync::Arc::new(AgentMemos::new(1 << 15, tables.clone()));
            let agent = || AgentSeat::new(&exp, seat, (1, 1), SeededDraws::new(8, Stream::Seat(seat)));
            let mut plain = agent();
            let mut shared = [agent().with_memos(memos.clone()), agent().with_memos(memos.clone())];
            let view = |replies: Vec<AgentReply>| format!("{replies:?}");
            for input in record.inputs() {
                let expected = view(plain.on_input(input.clone()).unwrap());
                for agent in &mut shared {
                    assert_eq!(view(agent.on_input(input.clone()).unwrap()), expected, "{name} {seat}");
                }
            }
            let ((model_hits, _), (decision_hits, decisions)) = (tables.models.counts(), memos.decisions.counts());
            assert!(model_hits >= 15 && decision_hits >= decisions, "{name} {seat}: {model_hits} {decision_hits}");
        }
    }
}

/// What a fit reads from a bag of `simulate --bag` is what the seat received and did in the
/// run: the record read from the bag equals the one kept while the same run is played.
#[test]
fn a_bags_seat_record_is_what_the_seat_lived() {
    let dir = std::env::temp_dir().join(format!("ii-fit-record-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    simulate_bag(&dir, &common::config("sim1_leaderless.yaml"), &["--seed", "31"]);
    let bag = interactive_inference::bag::read_messages(&dir.join("bag")).unwrap();
    let mut exp = bag.experiment.unwrap();
    exp.seed = 31;
    let session = interactive_inference::interface::boundary::Session::of(&exp);
    for seat in Seat::BOTH {
        let from_bag = SeatRecord::new(seat, interactive_inference::bag::seat_trials(&bag.messages, seat, &session));
        let lived = interactive_inference::fit::simulated_record(&exp, 1, seat).unwrap();
        assert_eq!(from_bag.trials.len(), 30);
        assert_eq!(from_bag, lived, "{seat}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// `fit-compare` as a user runs it on two participants: one simulated with the reference model
/// and one with the no-epistemic control (`efe: risk_only`); BIC picks the model each was
/// simulated with, and the model without interactive inference, the distance baseline and (for
/// the reference leader) the mean-field agent lose.
#[test]
fn model_comparison_picks_the_model_each_participant_was_simulated_with() {
    let dir = std::env::temp_dir().join(format!("ii-fit-compare-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    for (name, config) in [("reference", "sim2_leader_red.yaml"), ("risk_only", "sim2_no_epistemic.yaml")] {
        simulate_bag(&dir.join(name), &common::config(config), &["--seed", "3"]);
    }
    let mut cmd = bin();
    cmd.arg("fit-compare").arg(dir.join("reference/bag")).arg(dir.join("risk_only/bag"));
    let o = cmd
        .args(["--seat", "white", "--grid", "9", "--particles", "16", "--out"])
        .arg(dir.join("out"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(dir.join("out/comparison.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv.lines().skip(1).map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 10, "{csv}");
    for (bag, simulated) in [("reference/bag", "reference"), ("risk_only/bag", "risk_only")] {
        let mine: Vec<&Vec<&str>> = rows.iter().filter(|r| r[0].ends_with(bag)).collect();
        let best: Vec<&str> = mine.iter().filter(|r| r[10] == "true").map(|r| r[1]).collect();
        assert_eq!(best, [simulated], "{bag}: {csv}");
        let bic = |model: &str| mine.iter().find(|r| r[1] == model).unwrap()[7].parse::<f64>().unwrap();
        assert!(bic("no_interactive_inference") > bic(simulated) + 10.0, "{csv}");
        assert!(bic("distance_baseline") > bic(simulated) + 10.0, "{csv}");
    }
    // The reference leader's moves are far less likely under the mean-field agent (decision
    // 0029: it is certain of its partner's goal sooner).
    let reference: Vec<&Vec<&str>> = rows.iter().filter(|r| r[0].ends_with("reference/bag")).collect();
    let bic = |model: &str| reference.iter().find(|r| r[1] == model).unwrap()[7].parse::<f64>().unwrap();
    assert!(bic("mean_field") > bic("reference") + 10.0, "{csv}");
    let md = std::fs::read_to_string(dir.join("out/comparison.md")).unwrap();
    assert!(md.contains("| winner (BIC) |"), "{md}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `fit-recovery` as a user runs it, small: its files hold one row per participant, the
/// statistics recomputed from the rows, and the figure; a lapse cannot be simulated.
#[test]
fn fit_recovery_writes_rows_statistics_and_the_figure() {
    let dir = std::env::temp_dir().join(format!("ii-fit-recovery-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let run = |params: &str| {
        let mut cmd = bin();
        cmd.args(["fit-recovery", "--seat", "white", "--params", params, "--participants", "4", "--config"]);
        cmd.arg(common::config("sim2_leader_red.yaml")).args(["--particles", "8", "--islands", "2", "--grid", "7"]);
        cmd.args(["--range", "alpha=16:128", "--out"]).arg(&dir).output().unwrap()
    };
    let refused = run("lapse");
    assert_eq!(refused.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&refused.stderr).contains("no lapse"));
    let o = run("alpha");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(dir.join("recovery.csv")).unwrap();
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| {
            l.split(',')
                .enumerate()
                .filter(|(i, _)| [3, 4, 5, 6].contains(i))
                .map(|(_, v)| v.parse().unwrap())
                .collect()
        })
        .collect();
    assert_eq!(rows.len(), 4);
    assert!(rows.iter().all(|r| (16.0..=128.0).contains(&r[0]) && r[2] <= r[1] && r[1] <= r[3]), "{csv}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("recovery.json")).unwrap()).unwrap();
    let covered = rows.iter().filter(|r| r[2] <= r[0] && r[0] <= r[3]).count() as f64 / 4.0;
    assert_eq!(v["params"]["alpha"]["coverage"].as_f64(), Some(covered));
    assert_eq!(v["params"]["alpha"]["true_range"], serde_json::json!([16.0, 128.0]));
    for f in ["recovery_alpha.svg", "recovery_alpha.png"] {
        assert!(std::fs::metadata(dir.join(f)).unwrap().len() > 1000, "{f}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A fit does not write over an earlier one unless told to.
#[test]
fn a_fit_keeps_an_earlier_fit_unless_forced() {
    let dir = std::env::temp_dir().join(format!("ii-fit-keep-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    simulate_bag(&dir, &common::config("sim1_leaderless.yaml"), &["--trials", "2"]);
    let fit = |extra: &[&str]| {
        let mut cmd = bin();
        cmd.arg("fit").arg(dir.join("bag")).args([
            "--seat",
            "white",
            "--params",
            "none",
            "--particles",
            "4",
            "--islands",
            "2",
        ]);
        cmd.args(extra).arg("--out").arg(dir.join("fit")).output().unwrap()
    };
    assert!(fit(&[]).status.success());
    let before = std::fs::read(dir.join("fit/fit.json")).unwrap();
    let again = fit(&["--seed", "2"]);
    assert_eq!(again.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&again.stderr).contains("--force"));
    assert_eq!(std::fs::read(dir.join("fit/fit.json")).unwrap(), before, "the earlier fit is kept");
    assert!(fit(&["--seed", "2", "--force"]).status.success());
    assert_ne!(std::fs::read(dir.join("fit/fit.json")).unwrap(), before);
    let _ = std::fs::remove_dir_all(&dir);
}
