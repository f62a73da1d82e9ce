//! Forced-draw replay of a golden trace and the comparison of every recorded quantity
//! (`shared/fixtures/README.md`, "Replay with forced draws").

use super::format::{Trace, TraceAgent, TraceStep, TraceTrial};
use crate::dyad::{AgentSetup, DrawSource, Experiment, TrialRecord};
use crate::engine::{EfeTerms, PrecisionParams};
use crate::error::SimError;
use crate::maze::{paper_plans, policies::policy_table, CueKind, Goal, Maze, ModelVariant, Role, Seat};
use crate::protocol::run_trials;
use std::collections::BTreeMap;

/// Tolerances of `replay-trace`: a value passes when within either bound.
pub const REL_TOL: f64 = 1e-9;
/// Absolute bound.
pub const ABS_TOL: f64 = 1e-12;

/// Worst differences of one recorded quantity.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct QuantityDiff {
    /// Values compared.
    pub count: usize,
    /// Largest absolute difference.
    pub max_abs: f64,
    /// Largest relative difference `|a−b| / max(|a|, |b|)`.
    pub max_rel: f64,
    /// Values outside both tolerances (or unequal discrete values).
    pub failures: usize,
    /// Where the first failure happened.
    pub first_failure: Option<String>,
}

/// The result of a replay.
#[derive(Debug, Clone, Default)]
pub struct TraceReport {
    /// Per quantity name.
    pub quantities: BTreeMap<String, QuantityDiff>,
    /// A replay that could not continue (e.g. the trial ran longer than recorded).
    pub aborted: Option<String>,
}

impl TraceReport {
    /// No failure and not aborted.
    pub fn passed(&self) -> bool {
        self.aborted.is_none() && self.quantities.values().all(|q| q.failures == 0)
    }

    fn float(&mut self, name: &str, at: impl Fn() -> String, ours: f64, theirs: f64) {
        let q = self.quantities.entry(name.to_string()).or_default();
        q.count += 1;
        let abs = (ours - theirs).abs();
        let scale = ours.abs().max(theirs.abs());
        let rel = if scale > 0.0 { abs / scale } else { 0.0 };
        let bad = !(abs <= ABS_TOL || rel <= REL_TOL) || ours.is_nan() != theirs.is_nan();
        q.max_abs = q.max_abs.max(abs);
        q.max_rel = q.max_rel.max(rel);
        if bad {
            q.failures += 1;
            q.first_failure.get_or_insert_with(|| format!("{}: ours {ours:e}, trace {theirs:e}", at()));
        }
    }

    fn floats(&mut self, name: &str, at: &dyn Fn() -> String, ours: &[f64], theirs: &[f64]) {
        if ours.len() != theirs.len() {
            self.discrete(name, at, &ours.len(), &theirs.len());
            return;
        }
        for (i, (&a, &b)) in ours.iter().zip(theirs).enumerate() {
            self.float(name, || format!("{} [{i}]", at()), a, b);
        }
    }

    fn discrete<T: PartialEq + std::fmt::Debug>(&mut self, name: &str, at: &dyn Fn() -> String, ours: &T, theirs: &T) {
        let q = self.quantities.entry(name.to_string()).or_default();
        q.count += 1;
        if ours != theirs {
            q.failures += 1;
            q.first_failure.get_or_insert_with(|| format!("{}: ours {ours:?}, trace {theirs:?}", at()));
        }
    }
}

/// Builds the experiment a trace was recorded from.
pub fn experiment_from_trace(trace: &Trace) -> Result<Experiment, String> {
    let first = trace.trials.first().ok_or("trace has no trials")?;
    let maze = Maze::paper();
    let mut leader_goal = None;
    let mut setups = Vec::new();
    for (i, a) in first.agents.iter().enumerate() {
        let role = if a.role == 1 { Role::Leader } else { Role::Follower };
        let goal = if a.square == 1 { Goal::Blue } else { Goal::Red };
        if role == Role::Leader {
            leader_goal = Some(goal);
        }
        let start = maze.grid.cell(if i == 0 { 19 } else { 3 }).ok_or("no start cell")?;
        let mut initial = [0.0; 4];
        initial.iter_mut().zip(&a.d2).for_each(|(d, s)| *d = *s);
        setups.push(AgentSetup {
            role,
            start,
            precision: PrecisionParams { alpha: a.alpha, beta: a.beta, lambda: a.lambda, iterations: a.n_iter },
            initial_belief: initial,
        });
    }
    Experiment::check_seats(&setups)?;
    let mut variant = ModelVariant::default();
    if trace.no_clue == 1 {
        variant.a3 = CueKind::Uniform;
    }
    if trace.modality == "KL" {
        variant.efe = EfeTerms::RiskOnly;
    }
    Ok(Experiment {
        name: format!("trace_{}", trace.experiment),
        seed: 0,
        runs: 1,
        maze,
        plans: paper_plans(),
        agents: setups,
        joint_goal: leader_goal,
        variant,
        trials: trace.n_trials.min(trace.trials.len()),
        rebuild_every: 2,
        between_trials: Default::default(),
        changes_of_mind: Vec::new(),
    })
}

/// Draws answered from the trace (each machine of the replay holds a copy).
#[derive(Clone, Copy)]
struct ForcedDraws<'a> {
    trace: &'a Trace,
    trial: usize,
}

impl ForcedDraws<'_> {
    fn trial(&self) -> Result<&TraceTrial, SimError> {
        self.trace
            .trials
            .get(self.trial.wrapping_sub(1))
            .ok_or_else(|| SimError::Draw(format!("trial {} is not in the trace", self.trial)))
    }
    fn step(&self, seat: Seat, t: usize) -> Result<&TraceStep, SimError> {
        let trial = self.trial()?;
        trial.agents.get(seat.index()).and_then(|a| a.steps.get(t)).ok_or_else(|| {
            SimError::Draw(format!("trial {}: step {} of {} is not in the trace", self.trial, t + 1, seat.name()))
        })
    }
}

/// A recorded 1-based draw as a 0-based index into a distribution of `n` outcomes.
fn index(v: usize, n: usize, what: &str) -> Result<usize, SimError> {
    v.checked_sub(1)
        .filter(|&i| i < n)
        .ok_or_else(|| SimError::Draw(format!("{what} = {v}: not a 1-based index of {n} outcomes")))
}

impl DrawSource for ForcedDraws<'_> {
    fn begin_trial(&mut self, trial: usize) -> Result<(), SimError> {
        self.trial = trial;
        Ok(())
    }
    fn goal(&mut self, seat: Seat, _belief: &[f64]) -> Result<usize, SimError> {
        let a = self.trial()?.agents.get(seat.index()).ok_or_else(|| SimError::Draw("agent missing".into()))?;
        Ok(if a.square == 1 { 0 } else { 3 })
    }
    fn exchange(&mut self, seat: Seat, t: usize, p: &[f64]) -> Result<usize, SimError> {
        index(self.step(seat, t)?.s[2], p.len(), "s3")
    }
    fn action(&mut self, seat: Seat, t: usize, p: &[f64], _default: usize) -> Result<usize, SimError> {
        index(self.step(seat, t)?.u, p.len(), "u")
    }
    fn state(&mut self, seat: Seat, t: usize, factor: usize, p: &[f64]) -> Result<usize, SimError> {
        let s = self.step(seat, t)?.s_next.ok_or_else(|| SimError::Draw("s_next missing".into()))?;
        let v = s.get(factor).copied().ok_or_else(|| SimError::Draw(format!("s_next has no factor {factor}")))?;
        index(v, p.len(), "s_next")
    }
    fn observation(&mut self, seat: Seat, t: usize, m: usize, p: &[f64]) -> Result<usize, SimError> {
        let o = self.step(seat, t)?.o_next.ok_or_else(|| SimError::Draw("o_next missing".into()))?;
        let v = o.get(m).copied().ok_or_else(|| SimError::Draw(format!("o_next has no modality {m}")))?;
        index(v, p.len(), "o_next")
    }
    fn reset_uniform(&mut self, seat: Seat) -> Result<f64, SimError> {
        let draws =
            self.trial()?.reset_draws.ok_or_else(|| SimError::Draw(format!("trial {}: no reset draws", self.trial)))?;
        Ok(draws[seat.index()])
    }
}

/// Replays `trace` with its draws forced and compares every recorded quantity.
pub fn replay(trace: &Trace) -> TraceReport {
    let mut report = TraceReport::default();
    if let Err(e) = trace.check() {
        report.aborted = Some(e);
        return report;
    }
    let exp = match experiment_from_trace(trace) {
        Ok(e) => e,
        Err(e) => {
            report.aborted = Some(e);
            return report;
        }
    };
    for (seat, table) in [(Seat::White, &trace.v1), (Seat::Grey, &trace.v2)] {
        if let Ok(ours) = policy_table(&exp.plans, seat) {
            for (t, row) in table.iter().enumerate() {
                let at = || format!("{} policy table, t={}", seat.name(), t + 1);
                let mine: Vec<usize> = (0..ours.len()).map(|k| ours.action(k, t) + 1).collect();
                report.discrete("policy_table", &at, &mine, row);
            }
        }
    }
    match run_trials(&exp, 1, |_| ForcedDraws { trace, trial: 0 }) {
        Ok(records) => {
            for (record, trial) in records.iter().zip(&trace.trials) {
                compare_trial(&mut report, record, trial);
            }
        }
        Err(e) => report.aborted = Some(e.to_string()),
    }
    report
}

fn compare_trial(report: &mut TraceReport, ours: &TrialRecord, theirs: &TraceTrial) {
    let n = theirs.trial;
    let at = || format!("trial {n}");
    report.discrete("rebuild", &at, &ours.rebuild, &theirs.rebuild);
    report.discrete("t_end", &at, &ours.play.t_end, &theirs.t_end);
    report.discrete("outcome", &at, &ours.play.outcome.name().to_string(), &theirs.outcome);
    match (ours.reset_draws(), theirs.reset_draws) {
        (Some(a), Some(b)) => report.floats("reset_draws", &at, &a, &b),
        (a, b) => report.discrete("reset_draws", &at, &a.is_some(), &b.is_some()),
    }
    for (i, ta) in theirs.agents.iter().enumerate().take(2) {
        compare_agent(report, ours, i, ta, n);
    }
}

fn compare_agent(report: &mut TraceReport, ours: &TrialRecord, i: usize, ta: &TraceAgent, n: usize) {
    let oa = &ours.agents[i];
    let who = Seat::BOTH.get(i).map_or("?", |s| s.name());
    let at = || format!("trial {n} {who}");
    report.discrete("square", &at, &(oa.goal == Goal::Blue), &(ta.square == 1));
    report.discrete("true_context", &at, &(oa.true_context.index() + 1), &ta.true_context);
    report.floats("build_CB", &at, &oa.build_belief, &ta.build_cb);
    report.floats("d2", &at, &oa.prior_belief, &ta.d2);
    for f in 0..3 {
        report.floats("D", &at, &oa.priors[f], &ta.d[f]);
        let ln: Vec<f64> = oa.priors[f].iter().map(|&v| crate::engine::numeric::ln_eps(v)).collect();
        report.floats("lnD", &at, &ln, &ta.ln_d[f]);
    }
    for (g, c) in ta.ln_c.iter().enumerate() {
        report.floats("lnC", &at, &oa.ln_preferences[g], c);
    }
    match (&oa.salience, &ta.salience) {
        (Some(s), Some(t)) => {
            report.float("salience.m", at, s.m, t.m);
            for goal in 0..2 {
                let col = |v: &[[f64; 2]]| v.iter().map(|p| p[goal]).collect::<Vec<f64>>();
                report.floats("salience.xi", &at, &col(&s.xi), &t.xi[goal]);
                report.floats("salience.xi_att", &at, &col(&s.xi_att), &t.xi_att[goal]);
                report.floats("salience.xi_sharp", &at, &col(&s.xi_sharp), &t.xi_sharp[goal]);
            }
            for (a, b) in s.val.iter().zip(&t.val) {
                report.floats("salience.val", &at, a, b);
            }
            for (kc, tc) in s.kappa.iter().zip(&t.kappa) {
                for (a, b) in kc.iter().zip(tc) {
                    report.floats("salience.kappa", &at, a, b);
                }
            }
        }
        (a, b) => report.discrete("salience", &at, &a.is_some(), &b.is_some()),
    }
    let final_pos = ours.play.final_positions[i].number();
    report.discrete("final_position", &at, &final_pos, &ta.final_position);
    report.floats("d2_next", &at, &oa.next_belief, &ta.d2_next);
    let steps = &ours.play.steps[i];
    report.discrete("steps", &at, &steps.len(), &ta.steps.len());
    for (s, ts) in steps.iter().zip(&ta.steps) {
        compare_step(report, s, ts, &|| format!("trial {n} {who} t={}", ts.t));
    }
}

fn compare_step(report: &mut TraceReport, s: &crate::dyad::StepRecord, ts: &TraceStep, at: &dyn Fn() -> String) {
    let plus1 = |v: Option<usize>| v.map(|x| x + 1);
    report.discrete("s", at, &s.state.map(|x| x + 1), &ts.s);
    if ts.t > 1 {
        report.discrete("o", at, &s.observations.map(|x| x + 1), &ts.o);
    }
    report.discrete("u_prev_sampled", at, &plus1(s.prev_sampled), &ts.u_prev_sampled);
    report.discrete("u_prev_corrected", at, &plus1(s.prev_corrected), &ts.u_prev_corrected);
    report.discrete("s3_before_exchange", at, &plus1(s.other_before_exchange), &ts.s3_before_exchange);
    report.discrete("o2_before_exchange", at, &plus1(s.other_obs_before_exchange), &ts.o2_before_exchange);
    match (&s.exchange_distribution, &ts.s3_resample_p) {
        (Some(a), Some(b)) => report.floats("s3_resample_p", at, a, b),
        (a, b) => report.discrete("s3_resample_p", at, &a.is_some(), &b.is_some()),
    }
    let d = &s.decision;
    for f in 0..3 {
        report.floats("X", at, &d.posterior[f], &ts.x[f]);
    }
    let allowed: Vec<u16> = d.allowed.iter().map(|&k| k as u16 + 1).collect();
    report.discrete("allowed", at, &allowed, &ts.allowed);
    if allowed == ts.allowed {
        let g: Vec<f64> = d.values.iter().map(|v| v.g).collect();
        report.floats("G", at, &g, &ts.g);
        report.floats("pi", at, &d.pi, &ts.pi);
    }
    report.float("W", at, d.precision, ts.w);
    report.floats("W_iter", at, &d.precision_trace, &ts.w_iter);
    report.floats("P", at, &d.action_marginal, &ts.p);
    report.discrete("u", at, &(s.action + 1), &ts.u);
}
