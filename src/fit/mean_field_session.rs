//! The likelihood of a seat's recorded moves under the mean-field agent (decision 0029): a
//! deterministic alternative to the particle filter (`fit::filter`, decision 0025).
//!
//! Within a trial the agent is [`MeanFieldRuntime`]. The two draws that change the model
//! itself are marginalised exactly by carrying weighted *branches* (one [`AgentSession`]
//! each): a follower's goal at a rebuild (one branch per goal, weighted by the belief it is
//! drawn from, §9.1) and a follower's failure reset (reset with probability `1 − θ_reset`,
//! §10). Branches in the same state (the same model and belief, bit for bit) are merged; if
//! more than [`MAX_BRANCHES`] remain, the lightest are dropped and the rest renormalised
//! (`SessionLikelihood::resamplings` counts those prunings). Per move, the probability is
//! the branches' weighted mean, and each branch's weight is updated by Bayes' rule.

use super::filter::{p_long, MoveScore, SessionLikelihood};
use super::forced_draws::{model_move_probability, with_lapse};
use super::mean_field::{most_likely_own, MeanFieldRuntime};
use super::record::{RecordedTrial, SeatRecord};
use crate::analysis::plan_classes;
use crate::dyad::ModelKey;
use crate::dyad::{is_rebuild_trial, AgentMemos, AgentSession, DrawSource, Experiment, TableMemos};
use crate::engine::Workspace;
use crate::error::SimError;
use crate::maze::model::factor;
use crate::maze::{Context, Goal, PlanClass, Role, Seat};
use crate::protocol::{StepState, StepView};
use std::sync::Arc;

/// At most this many branches are carried; lighter ones are dropped.
pub const MAX_BRANCHES: usize = 16;

/// A session's draws answered by a branch's choice: a follower's goal (a context index) and
/// the failure-reset uniform; the mean-field agent draws nothing else.
#[derive(Debug, Clone, Copy)]
struct BranchChoice {
    goal: usize,
    reset_uniform: f64,
}

impl DrawSource for BranchChoice {
    fn goal(&mut self, _seat: Seat, _belief: &[f64]) -> Result<usize, SimError> {
        Ok(self.goal)
    }
    fn exchange(&mut self, _: Seat, _: usize, _: &[f64]) -> Result<usize, SimError> {
        Err(SimError::Draw("the mean-field agent draws no exchange".into()))
    }
    fn action(&mut self, _: Seat, _: usize, _: &[f64], _: usize) -> Result<usize, SimError> {
        Err(SimError::Draw("the mean-field agent draws no action".into()))
    }
    fn state(&mut self, _: Seat, _: usize, _: usize, _: &[f64]) -> Result<usize, SimError> {
        Err(SimError::Draw("the mean-field agent draws no state".into()))
    }
    fn observation(&mut self, _: Seat, _: usize, _: usize, _: &[f64]) -> Result<usize, SimError> {
        Err(SimError::Draw("the mean-field agent draws no observation".into()))
    }
    fn reset_uniform(&mut self, _seat: Seat) -> Result<f64, SimError> {
        Ok(self.reset_uniform)
    }
}

const NO_CHOICE: BranchChoice = BranchChoice { goal: 0, reset_uniform: 0.0 };

/// What makes two branches the same: the current model and the belief, bit for bit.
type BranchKey = (Option<ModelKey>, Vec<u64>);

/// One branch: the agent across trials with its weight.
struct Branch {
    session: AgentSession,
    weight: f64,
    /// The trial's runtime and the key of its model (for the policy-value memo), from
    /// [`Shared::begin`] to [`Shared::end`].
    runtime: Option<(MeanFieldRuntime, ModelKey)>,
}

/// What the driver shares between branches.
struct Shared<'a> {
    exp: &'a Experiment,
    seat: Seat,
    tables: &'a Arc<TableMemos>,
    memos: Arc<AgentMemos>,
    classes: Vec<PlanClass>,
    lapse: f64,
    ws: Workspace,
    pruned: usize,
}

/// The log-likelihood of `record`'s moves under the mean-field agent of `exp`'s recorded
/// seat, with lapse rate `lapse`; models and policy values are shared through `tables` with
/// the other likelihoods of a fit (as in [`super::session_likelihood_sharing`]). Exact
/// (no Monte-Carlo error): `std_error` is 0.
pub fn mean_field_likelihood(
    exp: &Experiment,
    record: &SeatRecord,
    lapse: f64,
    tables: &Arc<TableMemos>,
) -> Result<SessionLikelihood, SimError> {
    let conditioning = exp.variant.likelihood_conditioning;
    if conditioning != crate::engine::LikelihoodConditioning::TrueProcessStates {
        return Err(SimError::Unsupported {
            field: "variant likelihood_conditioning",
            value: serde_json::to_value(conditioning)
                .ok()
                .and_then(|v| v.as_str().map(String::from))
                .unwrap_or_else(|| format!("{conditioning:?}")),
            why: "the mean-field likelihood supports true_process_states only (decision 0029)",
        });
    }
    let mut shared = Shared {
        exp,
        seat: record.seat,
        tables,
        memos: Arc::new(AgentMemos::new(0, Arc::clone(tables))),
        classes: plan_classes(exp, record.seat),
        lapse,
        ws: Workspace::default(),
        pruned: 0,
    };
    let mut moves = Vec::with_capacity(record.n_moves());
    let mut log_likelihood = 0.0;
    let mut branches: Vec<Branch> = Vec::new();
    let mut run = None;
    for trial in &record.trials {
        if run != Some(trial.key.run) {
            run = Some(trial.key.run);
            let session = AgentSession::new(exp, record.seat).with_memos(Arc::clone(&shared.memos));
            branches = vec![Branch { session, weight: 1.0, runtime: None }];
        }
        branches = shared.begin(branches, trial)?;
        for state in &trial.states {
            if let Some(score) = shared.step(&mut branches, trial, state)? {
                log_likelihood += score.p_move.ln();
                moves.push(score);
            }
        }
        branches = shared.end(branches, trial)?;
    }
    Ok(SessionLikelihood { log_likelihood, std_error: 0.0, moves, resamplings: shared.pruned })
}

impl Shared<'_> {
    /// Changes of mind, the model (one branch per possible goal of a follower's rebuild) and
    /// the trial's runtime.
    fn begin(&mut self, branches: Vec<Branch>, trial: &RecordedTrial) -> Result<Vec<Branch>, SimError> {
        let (exp, seat) = (self.exp, self.seat);
        let n = trial.key.trial as usize;
        let rebuild = is_rebuild_trial(exp, n);
        let mut out = Vec::with_capacity(branches.len());
        for mut b in branches {
            b.session.apply_changes_of_mind(exp, n);
            if rebuild && exp.agent(seat).role == Role::Follower {
                for (goal, context, w) in goal_choices(b.session.belief()) {
                    let mut session = b.session.duplicate();
                    session.begin_trial(exp, true, &mut BranchChoice { goal: context, ..NO_CHOICE })?;
                    debug_assert_eq!(session.goal(), Some(goal));
                    out.push(Branch { session, weight: b.weight * w, runtime: None });
                }
            } else {
                b.session.begin_trial(exp, rebuild, &mut NO_CHOICE.clone())?;
                out.push(b);
            }
        }
        let mut out = self.merge(out)?;
        let (own, other) = (exp.agent(seat).start, exp.agent(seat.other()).start);
        for b in &mut out {
            b.runtime = Some((MeanFieldRuntime::new(b.session.model()?, own, other), b.session.model_key()?));
        }
        Ok(out)
    }

    /// Every branch answers the state; a recorded move is scored and reweighs them.
    fn step(
        &mut self,
        branches: &mut [Branch],
        trial: &RecordedTrial,
        state: &StepState,
    ) -> Result<Option<MoveScore>, SimError> {
        let t = state.key.step as usize - 1;
        let recorded = trial.moves.get(&state.key.step).copied();
        let view = (t > 0).then(|| StepView::of(state, self.seat)).transpose()?;
        let mut scored = Vec::with_capacity(branches.len());
        for b in branches.iter_mut() {
            let model = b.session.model()?;
            let (runtime, key) =
                b.runtime.as_mut().ok_or_else(|| SimError::Draw(format!("{}: no trial begun", state.key)))?;
            if let Some(view) = &view {
                runtime.observe_and_exchange(model, t, view)?;
            }
            let (tables, ws) = (self.tables, &mut self.ws);
            let decision = runtime.decide(model, t, &mut |posterior, allowed| {
                tables.policy_values(key, &model.model, (t, posterior, allowed), ws)
            });
            let p = &decision.action_marginal;
            let own = recorded.unwrap_or_else(|| most_likely_own(&model.model, p));
            runtime.commit(model, t, self.exp.horizon(), &decision, own);
            let mut belief = [0.0; 4];
            belief.iter_mut().zip(&decision.posterior[factor::CONTEXT]).for_each(|(b, v)| *b = *v);
            let p =
                recorded.map(|m| with_lapse(model_move_probability(p, m, model.model.default_action()), self.lapse));
            scored.push((p, belief, p_long(&self.classes, &decision)));
        }
        let Some(r#move) = recorded else { return Ok(None) };
        let cell = state.cells.get(self.seat.index()).copied();
        let cell = cell.ok_or_else(|| SimError::Draw(format!("{}: no cell of {}", state.key, self.seat)))?;
        let mut score = MoveScore { key: state.key, cell, r#move, p_move: 0.0, belief: [0.0; 4], p_long: 0.0 };
        for ((p, belief, long), b) in scored.iter().zip(branches.iter()) {
            let p = p.unwrap_or(0.0);
            score.p_move += b.weight * p;
            score.belief.iter_mut().zip(belief).for_each(|(acc, v)| *acc += b.weight * v);
            score.p_long += b.weight * long;
        }
        if score.p_move > 0.0 {
            for ((p, ..), b) in scored.iter().zip(branches.iter_mut()) {
                b.weight *= p.unwrap_or(0.0) / score.p_move;
            }
        }
        Ok(Some(score))
    }

    /// The between-trial update of every branch (a follower's failure splits it in two).
    fn end(&mut self, branches: Vec<Branch>, trial: &RecordedTrial) -> Result<Vec<Branch>, SimError> {
        let exp = self.exp;
        let reached: Option<Goal> = trial.end.result.goal();
        let splits = reached.is_none() && exp.agent(self.seat).role == Role::Follower;
        let threshold = exp.between_trials.reset_threshold.clamp(0.0, 1.0);
        let mut out = Vec::with_capacity(branches.len() * 2);
        for mut b in branches {
            let last = b.runtime.take().and_then(|(r, _)| r.context_posterior().map(<[f64]>::to_vec));
            if splits {
                let mut reset =
                    Branch { session: b.session.duplicate(), weight: b.weight * (1.0 - threshold), runtime: None };
                reset.session.end_trial(
                    exp,
                    reached,
                    last.as_deref(),
                    &mut BranchChoice { reset_uniform: 1.0, ..NO_CHOICE },
                )?;
                out.push(reset);
                b.weight *= threshold;
            }
            b.session.end_trial(exp, reached, last.as_deref(), &mut NO_CHOICE.clone())?;
            out.push(b);
        }
        self.merge(out)
    }

    /// Merges branches in the same state, drops those without weight, keeps at most
    /// [`MAX_BRANCHES`] and renormalises.
    fn merge(&mut self, branches: Vec<Branch>) -> Result<Vec<Branch>, SimError> {
        let mut out: Vec<(BranchKey, Branch)> = Vec::with_capacity(branches.len());
        for b in branches.into_iter().filter(|b| b.weight > 0.0) {
            let belief = b.session.belief().iter().map(|v| v.to_bits()).collect();
            let key = (b.session.model_key().ok(), belief);
            match out.iter_mut().find(|(k, _)| *k == key) {
                Some((_, kept)) => kept.weight += b.weight,
                None => out.push((key, b)),
            }
        }
        if out.len() > MAX_BRANCHES {
            out.sort_by(|a, b| b.1.weight.total_cmp(&a.1.weight));
            out.truncate(MAX_BRANCHES);
            self.pruned += 1;
        }
        let total: f64 = out.iter().map(|(_, b)| b.weight).sum();
        if total.is_nan() || total <= 0.0 {
            return Err(SimError::Draw("the mean-field agent's branches lost all weight".into()));
        }
        Ok(out
            .into_iter()
            .map(|(_, mut b)| {
                b.weight /= total;
                b
            })
            .collect())
    }
}

/// A follower's possible goals at a rebuild: per goal, the first context index the draw
/// would return for it and its probability under `belief` (the draw, MODEL.md §9.1).
fn goal_choices(belief: &[f64]) -> Vec<(Goal, usize, f64)> {
    let mut out: Vec<(Goal, usize, f64)> = Vec::new();
    for (i, (c, &w)) in Context::ALL.iter().zip(belief).enumerate().filter(|(_, (_, &w))| w > 0.0) {
        let goal = c.goals().0;
        match out.iter_mut().find(|(g, ..)| *g == goal) {
            Some((_, _, total)) => *total += w,
            None => out.push((goal, i, w)),
        }
    }
    out
}
