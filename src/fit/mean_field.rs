//! The mean-field agent of a fit (decision 0029): the reference agent of one seat within a
//! trial with every private draw of MODEL.md §7.2(e) and §8 replaced by its distribution.
//!
//! The reference agent draws, privately, the next state of the partner's position after its
//! sampled joint action, the cue and outcome observations (o3, o4) of its own process, and
//! the exchange's resample of the partner's "true" position; Eq. 3a then conditions on those
//! draws (the likelihood term at the true process states, MODEL.md §7.2(a)). This agent
//! carries instead the exact distribution of the private partner position before the
//! observations, derives from it the joint distribution of (o3, o4) and of the resampled
//! position, and puts into Eq. 3a the *expected* log likelihood under that distribution:
//!
//! `X_f(j) = σ( prior_f(j) + E[ Σ_g ln A_g(o_g | s_f = j, s_−f) ] )`.
//!
//! After its decision the private position moves under the joint actions whose own component
//! is the recorded move, weighted by the action marginal restricted to it. The private
//! context state stays the true one (its transition is the identity up to the `p0` leak,
//! ~3·10⁻⁷ per step, neglected). No random number is drawn: the agent is a deterministic
//! function of what the seat saw.
//!
//! Pure: no I/O, no clock.

use super::forced_draws::{model_move_probability, own_move_probability, partner_given_own};
use crate::engine::numeric::{argmax, softmax_in_place};
use crate::engine::{decide_from_posterior, estimate_states_with_evidence, Beliefs, Decision, PolicyValue};
use crate::engine::{GenerativeModel, StepInput};
use crate::error::SimError;
use crate::maze::model::{factor, modality};
use crate::maze::{AgentModel, Cell, JointAction, Move};
use crate::protocol::StepView;

/// What the agent expects after an exchange.
#[derive(Debug, Clone)]
struct Observed {
    /// Every modality's observation: own and partner position from the world, cue and
    /// outcome their most likely values (for the record; the evidence uses them all).
    observations: [usize; 4],
    /// Distribution of the exchange's resample of the private partner position.
    other: Vec<f64>,
    /// The expected log likelihood of every factor's states (Eq. 3a's evidence term).
    evidence: Beliefs,
}

/// One trial of the mean-field agent.
#[derive(Debug, Clone)]
pub struct MeanFieldRuntime {
    own: usize,
    context: usize,
    /// Distribution of the private partner position before the next observation.
    other: Vec<f64>,
    observations: [usize; 4],
    observed: Option<Observed>,
    posterior: Option<Beliefs>,
    history: Vec<usize>,
}

/// Values of (o3, o4) below this probability are dropped (the `p0` leak gives impossible
/// ones about 10⁻⁷); the rest are renormalised.
const MIN_OBSERVED: f64 = 1e-6;

impl MeanFieldRuntime {
    /// At a trial's start: both seats at their start cells, the private context the model's
    /// true one.
    pub fn new(model: &AgentModel, own: Cell, other: Cell) -> Self {
        let n = model.model.factor_sizes()[factor::OTHER];
        let mut at_start = vec![0.0; n];
        if let Some(p) = at_start.get_mut(other.index()) {
            *p = 1.0;
        }
        Self {
            own: own.index(),
            context: model.true_context.index(),
            other: at_start,
            observations: [own.index(), other.index(), 0, 0],
            observed: None,
            posterior: None,
            history: Vec::new(),
        }
    }

    /// The last decision's context posterior.
    pub fn context_posterior(&self) -> Option<&[f64]> {
        self.posterior.as_ref().and_then(|p| p.get(factor::CONTEXT)).map(Vec::as_slice)
    }

    /// After the world moved everyone (step `t` > 0): the distribution of the private
    /// observations, the exchange with the partner's move and observation (§8), and the
    /// expected evidence of each value of the observations.
    pub fn observe_and_exchange(&mut self, model: &AgentModel, t: usize, view: &StepView) -> Result<(), SimError> {
        let mine = self
            .history
            .last_mut()
            .ok_or_else(|| SimError::Draw(format!("step {t}: the mean-field agent has no previous action")))?;
        let own_move = JointAction::from_index(*mine).map_or(Move::Wait, |j| j.own);
        *mine = JointAction { own: own_move, other: view.partner_move }.index();
        self.own = view.own_cell.index();
        self.observations[modality::OWN] = view.own_observation.index();
        self.observations[modality::OTHER] = view.partner_observation.index();
        self.observed = Some(self.expect(&model.model));
        Ok(())
    }

    /// The distribution of (o3, o4) from the private position and, per value, the exchange's
    /// resample distribution and the expected log likelihood of every factor's states;
    /// returned as their mixture (the expected log likelihood is linear in the weights).
    fn expect(&self, model: &GenerativeModel) -> Observed {
        let a = model.likelihoods();
        let n = self.other.len();
        let (cue, outcome) = (&a[modality::CUE], &a[modality::OUTCOME]);
        let (n3, n4) = (cue.n_outcomes(), outcome.n_outcomes());
        let at = |j: usize| state_of(self.own, self.context, j);
        let mut p34 = vec![0.0; n3 * n4];
        for (k, &w) in self.other.iter().enumerate().filter(|(_, &w)| w > 0.0) {
            for o3 in 0..n3 {
                let c = w * cue.prob(o3, &at(k));
                for o4 in 0..n4 {
                    p34[o3 * n4 + o4] += c * outcome.prob(o4, &at(k));
                }
            }
        }
        let sizes = model.factor_sizes();
        let mut mixed = Observed {
            observations: self.observations,
            other: vec![0.0; n],
            evidence: sizes.iter().map(|&s| vec![0.0; s]).collect(),
        };
        let likeliest = argmax(&p34);
        mixed.observations[modality::CUE] = likeliest / n4;
        mixed.observations[modality::OUTCOME] = likeliest % n4;
        let kept: f64 = p34.iter().filter(|&&p| p >= MIN_OBSERVED).sum();
        for (i, &p) in p34.iter().enumerate().filter(|(_, &p)| p >= MIN_OBSERVED) {
            let w = p / kept;
            let mut observations = self.observations;
            observations[modality::CUE] = i / n4;
            observations[modality::OUTCOME] = i % n4;
            // The exchange's resample (§8 step 3): σ_j(Σ_g ln A_g(o_g | own, context, j)).
            let mut other: Vec<f64> =
                (0..n).map(|j| crate::engine::log_likelihood_at(model, &observations, &at(j))).collect();
            softmax_in_place(&mut other);
            let evidence = self.evidence(model, &observations, &other);
            mixed.other.iter_mut().zip(&other).for_each(|(m, r)| *m += w * r);
            for (m, e) in mixed.evidence.iter_mut().zip(&evidence) {
                m.iter_mut().zip(e).for_each(|(m, e)| *m += w * e);
            }
        }
        mixed
    }

    /// `E[Σ_g ln A_g(o_g | s_f = j, s_−f)]` for every factor `f` and state `j`, over the
    /// resampled partner position `other`; own position and context are the process's.
    fn evidence(&self, model: &GenerativeModel, observations: &[usize], other: &[f64]) -> Beliefs {
        let over_partner = |own: usize, context: usize| -> f64 {
            let mut total = 0.0;
            for (k, &w) in other.iter().enumerate().filter(|(_, &w)| w > 0.0) {
                total += w * crate::engine::log_likelihood_at(model, observations, &state_of(own, context, k));
            }
            total
        };
        let sizes = model.factor_sizes();
        let mut evidence: Beliefs = sizes.iter().map(|&s| vec![0.0; s]).collect();
        for (j, v) in evidence[factor::OWN].iter_mut().enumerate() {
            *v = over_partner(j, self.context);
        }
        for (c, v) in evidence[factor::CONTEXT].iter_mut().enumerate() {
            *v = over_partner(self.own, c);
        }
        for (j, v) in evidence[factor::OTHER].iter_mut().enumerate() {
            *v = crate::engine::log_likelihood_at(model, observations, &state_of(self.own, self.context, j));
        }
        evidence
    }

    /// Decides at step `t`: Eq. 3a with the expected evidence, then Eq. 4, 3b-3c.
    pub fn decide(
        &mut self,
        model: &AgentModel,
        t: usize,
        values_of: &mut dyn FnMut(&Beliefs, &[usize]) -> Vec<PolicyValue>,
    ) -> Decision {
        let model = &model.model;
        let observed = self.observed.get_or_insert_with(|| Observed {
            observations: self.observations,
            other: self.other.clone(),
            evidence: Vec::new(),
        });
        let state = state_of(self.own, self.context, argmax(&observed.other));
        let input = StepInput {
            t,
            observations: &observed.observations,
            process_state: &state,
            previous: self.posterior.as_ref(),
            history: &self.history,
        };
        let posterior = estimate_states_with_evidence(model, &input, &observed.evidence);
        decide_from_posterior(model, &input, posterior, values_of)
    }

    /// After [`MeanFieldRuntime::decide`] at step `t`: the agent made own move `own`. Moves
    /// the private partner position under it and keeps the posterior for the next step.
    pub fn commit(&mut self, model: &AgentModel, t: usize, horizon: usize, decision: &Decision, own: Move) {
        let observed = self.observed.take();
        if t + 1 < horizon {
            let private = observed.map_or_else(|| self.other.clone(), |o| o.other);
            self.other = moved_partner(&model.model, &decision.action_marginal, own, &private);
        }
        self.history.push(JointAction { own, other: Move::Wait }.index());
        self.posterior = Some(decision.posterior.clone());
    }
}

/// The process state with these own position, context and partner position.
fn state_of(own: usize, context: usize, other: usize) -> [usize; 3] {
    let mut s = [0; 3];
    s[factor::OWN] = own;
    s[factor::CONTEXT] = context;
    s[factor::OTHER] = other;
    s
}

/// The model's probability of each own move (in [`Move::ALL`] order) under the action
/// marginal `p`, the missing mass on the default action's.
pub fn own_move_probabilities(model: &GenerativeModel, p: &[f64]) -> [f64; 5] {
    Move::ALL.map(|m| model_move_probability(p, m, model.default_action()))
}

/// The own move with the most mass under the action marginal (ties: the first in
/// [`Move::ALL`]); what the agent is taken to have done where no move was recorded.
pub fn most_likely_own(model: &GenerativeModel, p: &[f64]) -> Move {
    Move::ALL[argmax(&own_move_probabilities(model, p))]
}

/// The private partner position after the joint actions with own component `own`: the
/// partner part weighted as the reference samples it (`partner_given_own`), each moving the
/// distribution `private` under `B_other`.
fn moved_partner(model: &GenerativeModel, p: &[f64], own: Move, private: &[f64]) -> Vec<f64> {
    let b = &model.transitions()[factor::OTHER];
    let mass = own_move_probability(p, own);
    let mut next = vec![0.0; private.len()];
    let mut moved = vec![0.0; private.len()];
    let partner = partner_given_own(p, own, mass);
    let weights: Vec<(Move, f64)> = match partner {
        Some(w) => Move::ALL.iter().copied().zip(w).filter(|&(_, w)| w > 0.0).collect(),
        None => vec![(Move::Wait, 1.0)],
    };
    for (other, w) in weights {
        b.propagate(JointAction { own, other }.index(), private, &mut moved);
        next.iter_mut().zip(&moved).for_each(|(n, m)| *n += w * m);
    }
    next
}
