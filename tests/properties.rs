//! Property tests of the engine: normalisation, non-negative divergences, G = −(risk +
//! ambiguity), structured sums equal dense ones, determinism under a seed.

use interactive_inference::dyad::{admissible, update_belief, AgentOutcomeView, SeededDraws};
use interactive_inference::engine::numeric::kl_divergence;
use interactive_inference::engine::{decide, DenseLikelihood, Likelihood, PrecisionParams, StepInput, Workspace};
use interactive_inference::maze::{
    build_agent_model, paper_plans, AgentBuild, AgentModel, Goal, Maze, ModelVariant, Role, Seat,
};
use interactive_inference::protocol::run_trials;
use proptest::prelude::*;

fn normalised(v: Vec<f64>) -> Vec<f64> {
    let s: f64 = v.iter().sum();
    v.into_iter().map(|x| x / s).collect()
}

fn dist(n: usize) -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(0.001f64..1.0, n).prop_map(normalised)
}

fn model(role: Role, goal: Goal, belief: &[f64; 4], variant: ModelVariant) -> AgentModel {
    let maze = Maze::paper();
    let plans = paper_plans();
    build_agent_model(
        &maze,
        &AgentBuild {
            seat: Seat::White,
            role,
            goal,
            build_belief: belief,
            prior_belief: belief,
            own_start: maze.grid.cell(19).unwrap(),
            other_start: maze.grid.cell(3).unwrap(),
            precision: PrecisionParams::reference(64.0),
            plans: &plans,
        },
        &variant,
    )
    .unwrap()
}

fn dense_copy(a: &dyn Likelihood) -> DenseLikelihood {
    let n_o = a.n_outcomes();
    let mut t = vec![0.0; n_o * 21 * 4 * 21];
    for o in 0..n_o {
        for s1 in 0..21 {
            for c in 0..4 {
                for s3 in 0..21 {
                    t[o * 1764 + (s1 * 4 + c) * 21 + s3] = a.prob(o, &[s1, c, s3]);
                }
            }
        }
    }
    DenseLikelihood::from_normalised(n_o, &[21, 4, 21], t)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn structured_predictions_equal_dense_sums(x1 in dist(21), x2 in dist(4), x3 in dist(21), m in 0.3f64..1.0, leader in any::<bool>()) {
        let belief = [m, 0.0, 0.0, 1.0 - m];
        let role = if leader { Role::Leader } else { Role::Follower };
        let built = model(role, Goal::Blue, &belief, ModelVariant::default());
        let x: [&[f64]; 3] = [&x1, &x2, &x3];
        for a in built.model.likelihoods() {
            let dense = dense_copy(a.as_ref());
            let mut q = vec![0.0; a.n_outcomes()];
            let mut qd = q.clone();
            let h = a.predict(&x, &mut q);
            let hd = dense.predict(&x, &mut qd);
            prop_assert!((h - hd).abs() <= 1e-12 * hd.abs().max(1.0));
            for (a, b) in q.iter().zip(&qd) {
                prop_assert!((a - b).abs() <= 1e-14);
            }
            prop_assert!((q.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn decisions_are_normalised_and_values_split(x1 in dist(21), x2 in dist(4), x3 in dist(21), t in 1usize..9, u in 0usize..25, m in 0.3f64..0.8) {
        let belief = [m, 0.0, 0.0, 1.0 - m];
        let built = model(Role::Follower, Goal::Red, &belief, ModelVariant::default());
        let prev = vec![x1, x2, x3];
        let history = vec![u; t];
        let input = StepInput { t, observations: &[10, 4, 3, 1], process_state: &[10, 3, 4], previous: Some(&prev), history: &history };
        let d = decide(&built.model, &input, &mut Workspace::default());
        for x in &d.posterior {
            prop_assert!((x.iter().sum::<f64>() - 1.0).abs() < 1e-12);
            prop_assert!(x.iter().all(|v| v.is_finite() && *v >= 0.0));
        }
        let total_p: f64 = d.action_marginal.iter().sum();
        if d.allowed.is_empty() {
            prop_assert_eq!(total_p, 0.0);
        } else {
            prop_assert!((d.pi.iter().sum::<f64>() - 1.0).abs() < 1e-12);
            prop_assert!((total_p - 1.0).abs() < 1e-12);
        }
        prop_assert!(d.precision > 0.0 && d.precision.is_finite());
        for v in &d.values {
            prop_assert!((v.risk + v.ambiguity + v.g).abs() <= 1e-9 * v.g.abs().max(1.0));
            prop_assert!(v.ambiguity >= 0.0 && v.g <= 1e-9);
        }
    }

    #[test]
    fn kl_is_non_negative_and_zero_on_equal(p in dist(4), q in dist(4)) {
        prop_assert!(kl_divergence(&p, &q) >= -1e-15);
        prop_assert!(kl_divergence(&p, &p).abs() < 1e-15);
    }

    #[test]
    fn between_trial_beliefs_stay_admissible_and_capped(b in 0.0f64..1.0, x in dist(4), success in 0u8..3, r in 0.0f64..1.0, leader in any::<bool>()) {
        let (role, belief) = if leader { (Role::Leader, vec![0.0, 0.0, b, 1.0 - b]) } else { (Role::Follower, vec![b, 0.0, 0.0, 1.0 - b]) };
        let reached = match success { 0 => None, 1 => Some(Goal::Red), _ => Some(Goal::Blue) };
        let view = AgentOutcomeView { role, goal: Goal::Red, belief: &belief, last_posterior: &x };
        let e = update_belief(&Default::default(), &view, reached, Some(r));
        prop_assert!((e.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        prop_assert!(e.iter().all(|v| *v <= 0.7 + 1e-12 && *v >= 0.0));
        let ok = admissible(role, Goal::Red);
        prop_assert!(e.iter().zip(ok).all(|(v, a)| a || *v == 0.0));
    }

    #[test]
    fn a_seed_determines_the_run(seed in any::<u64>(), run in 1u64..1000) {
        let cfg = interactive_inference::config::load(&std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("config/sim2_leader_red.yaml")).unwrap();
        let mut exp = cfg.experiment;
        exp.trials = 3;
        let a = run_trials(&exp, run as usize, |s| SeededDraws::new(seed, s)).unwrap();
        let b = run_trials(&exp, run as usize, |s| SeededDraws::new(seed, s)).unwrap();
        for (x, y) in a.iter().zip(&b) {
            prop_assert_eq!(&x.play.steps[0], &y.play.steps[0]);
            prop_assert_eq!(&x.play.steps[1], &y.play.steps[1]);
            prop_assert_eq!(&x.agents[0].next_belief, &y.agents[0].next_belief);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(40))]

    /// The shared-prefix, per-factor-summary evaluation equals the direct transcription of
    /// MODEL.md §7.2(b) for every variant that changes the likelihoods or the EFE terms.
    #[test]
    fn fast_policy_values_equal_the_plain_transcription(
        x1 in dist(21), x2 in dist(4), x3 in dist(21), t in 0usize..9, m in 0.3f64..1.0,
        variant_ix in 0usize..5, leader in any::<bool>(), subset in prop::collection::vec(any::<bool>(), 25),
    ) {
        use interactive_inference::engine::{evaluate_policies, evaluate_policies_plain};
        use interactive_inference::engine::EfeTerms;
        use interactive_inference::maze::{CueKind, CueOwnSalience};
        let mut variant = ModelVariant::default();
        match variant_ix {
            1 => variant.a3 = CueKind::Uniform,
            2 => variant.efe = EfeTerms::RiskOnly,
            3 => variant.a3_own_salience = CueOwnSalience::Unsharpened,
            4 => variant.a2_wrong_mass = interactive_inference::maze::WrongMass::Spread,
            _ => {}
        }
        let role = if leader { Role::Leader } else { Role::Follower };
        let built = model(role, Goal::Red, &[0.0, 0.0, 1.0 - m, m], variant);
        let posterior = vec![x1, x2, x3];
        let policies: Vec<usize> = (0..25).filter(|&k| subset[k]).collect();
        let fast = evaluate_policies(&built.model, &posterior, t, &policies, &mut Workspace::default());
        let plain = evaluate_policies_plain(&built.model, &posterior, t, &policies);
        for (a, b) in fast.iter().zip(&plain) {
            prop_assert!((a.g - b.g).abs() <= 1e-10 * b.g.abs().max(1.0), "{} vs {}", a.g, b.g);
            prop_assert!((a.ambiguity - b.ambiguity).abs() <= 1e-10 * b.ambiguity.abs().max(1.0));
        }
    }
}

/// Every variant switch runs whole trials end to end and keeps the engine's invariants.
#[test]
fn every_variant_runs_whole_trials() {
    use interactive_inference::engine::{EfeTerms, LikelihoodConditioning, PolicyFilter, StatePrior};
    use interactive_inference::maze::{CueKind, CueOwnSalience, WrongMass};
    let base = interactive_inference::config::load(
        &std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("config/sim2_leader_red.yaml"),
    )
    .unwrap();
    type SetVariant = Box<dyn Fn(&mut ModelVariant)>;
    let variants: Vec<(&str, SetVariant)> = vec![
        ("ln_of_bx", Box::new(|v: &mut ModelVariant| v.state_prior = StatePrior::LnOfBx)),
        (
            "posterior_mean_field",
            Box::new(|v: &mut ModelVariant| v.likelihood_conditioning = LikelihoodConditioning::PosteriorMeanField),
        ),
        ("full_history", Box::new(|v: &mut ModelVariant| v.policy_filter = PolicyFilter::FullHistory)),
        ("receding_horizon", Box::new(|v: &mut ModelVariant| v.policy_filter = PolicyFilter::RecedingHorizon)),
        ("risk_only", Box::new(|v: &mut ModelVariant| v.efe = EfeTerms::RiskOnly)),
        ("uniform", Box::new(|v: &mut ModelVariant| v.a3 = CueKind::Uniform)),
        ("unsharpened", Box::new(|v: &mut ModelVariant| v.a3_own_salience = CueOwnSalience::Unsharpened)),
        ("spread", Box::new(|v: &mut ModelVariant| v.a2_wrong_mass = WrongMass::Spread)),
    ];
    for (name, set) in variants {
        let mut exp = base.experiment.clone();
        set(&mut exp.variant);
        exp.trials = 4;
        let records = run_trials(&exp, 1, |s| SeededDraws::new(3, s)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(records.len(), 4, "{name}");
        for r in &records {
            for steps in &r.play.steps {
                for s in steps {
                    let d = &s.decision;
                    for x in &d.posterior {
                        assert!((x.iter().sum::<f64>() - 1.0).abs() < 1e-9, "{name}: posterior not normalised");
                    }
                    assert!(
                        d.values.iter().all(|v| v.g.is_finite() && (v.g + v.risk + v.ambiguity).abs() < 1e-9),
                        "{name}"
                    );
                    if !d.allowed.is_empty() {
                        assert!((d.action_marginal.iter().sum::<f64>() - 1.0).abs() < 1e-9, "{name}");
                    }
                }
            }
            for a in &r.agents {
                assert!((a.next_belief.iter().sum::<f64>() - 1.0).abs() < 1e-12, "{name}");
            }
        }
        // The variant changes what the agents compute.
        let reference = run_trials(
            &{
                let mut e = base.experiment.clone();
                e.trials = 4;
                e
            },
            1,
            |s| SeededDraws::new(3, s),
        )
        .unwrap();
        let differs = records.iter().zip(&reference).any(|(a, b)| {
            a.play.steps[0][0].decision.values != b.play.steps[0][0].decision.values
                || a.play.steps[0].len() != b.play.steps[0].len()
                || a.play.steps[0]
                    .iter()
                    .zip(&b.play.steps[0])
                    .any(|(x, y)| x.decision.posterior != y.decision.posterior)
        });
        assert!(differs, "{name}: the switch had no effect");
    }
}
