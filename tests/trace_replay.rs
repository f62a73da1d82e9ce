//! Every golden trace of the authors' code replays with forced draws, every recorded quantity
//! within 1e-9 relative or 1e-12 absolute (shared/fixtures/README.md).

mod common;

use interactive_inference::trace::{load, replay};

#[test]
fn every_fixture_trace_replays_exactly() {
    for name in common::TRACES {
        let trace = load(&common::fixture(name)).expect("trace loads");
        let report = replay(&trace);
        assert!(report.aborted.is_none(), "{name}: aborted: {:?}", report.aborted);
        for (q, d) in &report.quantities {
            assert_eq!(d.failures, 0, "{name}: {q}: {:?}", d.first_failure);
        }
        // The quantities the issue names are all compared, and many times.
        for q in ["X", "G", "pi", "W", "W_iter", "P", "s3_resample_p", "allowed", "d2_next", "salience.kappa"] {
            let n = report.quantities.get(q).map_or(0, |d| d.count);
            assert!(n > 0, "{name}: {q} was never compared");
        }
        assert!(report.passed());
    }
}

#[test]
fn a_perturbed_trace_fails_the_replay() {
    let mut trace = load(&common::fixture("trace_LF_RED_rep100.json")).expect("trace loads");
    let step = &mut trace.trials[1].agents[0].steps[1];
    step.g[0] *= 1.0 + 1e-8;
    let report = replay(&trace);
    assert!(!report.passed());
    assert_eq!(report.quantities["G"].failures, 1);
}

#[test]
fn a_forced_action_the_model_cannot_explain_changes_the_flow() {
    // Forcing a different own action at step 1 changes the allowed set at step 2.
    let mut trace = load(&common::fixture("trace_FF_rep100.json")).expect("trace loads");
    let u = &mut trace.trials[0].agents[0].steps[0].u;
    *u = if *u == 25 { 1 } else { 25 };
    assert!(!replay(&trace).passed());
}

#[test]
fn special_cases_named_by_the_fixtures_are_present() {
    // KL trial 3, t = 2 has no allowed policy: W still iterates, P(u) = 0, u = 25.
    let trace = load(&common::fixture("trace_KL_rep100.json")).expect("trace loads");
    let step = &trace.trials[2].agents[0].steps[1];
    assert!(step.allowed.is_empty());
    assert_eq!(step.u, 25);
    assert!(common::close(step.w, 15.996339, 0.0, 1e-6));
    assert!(replay(&trace).passed());
}
