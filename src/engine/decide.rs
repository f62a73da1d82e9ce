//! One agent's inference-and-action step (paper Eq. 3a-3c and 4, MODEL.md §7.2 (a)-(d)).
//!
//! * state estimation: `X_f = σ(Σ_g ln A_g[o_g | …] + (ln B_f[u]) · X_f(t−1))` (Eq. 3a);
//! * policy values: `G_π = Σ_τ Σ_g [ −ambiguity − risk ]` over the remaining horizon (Eq. 4);
//! * precision: `N` fixed-point iterations of `γ = α / b`, `b ← λ b + (1−λ)(β − π·G)` (Eq. 3c);
//! * policy posterior `π = σ(γ G)` (Eq. 3b) and the action marginal `P(u)`.

use super::efe::evaluate_policies;
pub use super::efe::Workspace;
use super::model::GenerativeModel;
use super::options::{LikelihoodConditioning, PolicyFilter, StatePrior};
pub use super::values::{Beliefs, PolicyValue};
use crate::engine::numeric::{dot, ln_eps, softmax, softmax_in_place};

/// What the agent knows at step `t` (0-based) before deciding.
#[derive(Debug, Clone, Copy)]
pub struct StepInput<'a> {
    /// Step index, 0-based (`t = 1` of the paper is 0).
    pub t: usize,
    /// Current observation of every modality (ignored at `t = 0`, as in the reference).
    pub observations: &'a [usize],
    /// The agent's private generative-process state (used by the reference conditioning).
    pub process_state: &'a [usize],
    /// Posterior of the previous step (required for `t > 0`).
    pub previous: Option<&'a Beliefs>,
    /// Executed (corrected) controls of the trial so far; the last one drives `ln B`.
    pub history: &'a [usize],
}

/// Result of one step: everything the reference records (MODEL.md §7.1).
#[derive(Debug, Clone, PartialEq)]
pub struct Decision {
    /// Posterior marginals `X_f` at this step.
    pub posterior: Beliefs,
    /// Allowed policies (indices into the policy table, ascending).
    pub allowed: Vec<usize>,
    /// Value of every allowed policy, aligned with `allowed`.
    pub values: Vec<PolicyValue>,
    /// Policy posterior of the last precision iteration, aligned with `allowed`.
    pub pi: Vec<f64>,
    /// Precision `γ` after the last iteration.
    pub precision: f64,
    /// Precision after each iteration.
    pub precision_trace: Vec<f64>,
    /// Action marginal `P(u)` over all controls.
    pub action_marginal: Vec<f64>,
}

/// Runs one full step: state estimation, policy values, precision, policy posterior and
/// action marginal.
pub fn decide(model: &GenerativeModel, input: &StepInput<'_>, ws: &mut Workspace) -> Decision {
    decide_with_values(model, input, &mut |posterior, allowed| {
        evaluate_policies(model, posterior, input.t, allowed, ws)
    })
}

/// [`decide`] with the policy values (Eq. 4) of the step's posterior and allowed policies
/// taken from `values_of`, which must return what [`evaluate_policies`] would (a memo of them:
/// they do not depend on the precision prior, decision 0026).
pub fn decide_with_values(
    model: &GenerativeModel,
    input: &StepInput<'_>,
    values_of: &mut dyn FnMut(&Beliefs, &[usize]) -> Vec<PolicyValue>,
) -> Decision {
    decide_from_posterior(model, input, estimate_states(model, input), values_of)
}

/// [`decide_with_values`] from a given state posterior (Eq. 3a done elsewhere, as by a
/// fit's mean-field agent from its expected evidence, [`estimate_states_with_evidence`]):
/// policy values, precision, policy posterior and action marginal.
pub fn decide_from_posterior(
    model: &GenerativeModel,
    input: &StepInput<'_>,
    posterior: Beliefs,
    values_of: &mut dyn FnMut(&Beliefs, &[usize]) -> Vec<PolicyValue>,
) -> Decision {
    let allowed = allowed_policies(model, input);
    let values = values_of(&posterior, &allowed);
    let g: Vec<f64> = values.iter().map(|v| v.g).collect();
    let (pi, precision, precision_trace) = precision_iterations(model, &g);
    let mut action_marginal = vec![0.0; model.n_actions()];
    if input.t < model.policies().horizon() {
        for (&k, &p) in allowed.iter().zip(&pi) {
            action_marginal[model.policies().action(k, input.t)] += p;
        }
    }
    Decision { posterior, allowed, values, pi, precision, precision_trace, action_marginal }
}

/// The log state priors of Eq. 3a (`(ln B_f[u]) · X_f(t−1)` or its variant, MODEL.md
/// §14.2), with the previous posterior and last control; `None` at a trial's first step (or
/// without a previous posterior), where the posterior is the prior `D` itself.
fn log_state_priors<'a>(model: &GenerativeModel, input: &StepInput<'a>) -> Option<(Beliefs, &'a Beliefs, usize)> {
    let (previous, last) = match (input.previous, input.history.last()) {
        (Some(p), Some(&a)) if input.t > 0 => (p, a),
        _ => return None,
    };
    let transitions = model.transitions();
    let priors = model
        .factor_sizes()
        .iter()
        .enumerate()
        .map(|(f, &size)| {
            let mut out = vec![0.0; size];
            match model.options().state_prior {
                StatePrior::LnBTimesX => transitions[f].ln_prior(last, &previous[f], &mut out),
                StatePrior::LnOfBx => {
                    transitions[f].propagate(last, &previous[f], &mut out);
                    out.iter_mut().for_each(|v| *v = ln_eps(*v));
                }
            }
            out
        })
        .collect();
    Some((priors, previous, last))
}

/// Eq. 3a with a given log evidence: `X_f = σ(prior_f + evidence[f])`, the prior as in
/// [`estimate_states`] (and the posterior `D` itself at a trial's first step, where the
/// reference ignores the observations). A fit's mean-field agent passes its expected log
/// likelihood here (decision 0029).
pub fn estimate_states_with_evidence(model: &GenerativeModel, input: &StepInput<'_>, evidence: &Beliefs) -> Beliefs {
    let Some((priors, ..)) = log_state_priors(model, input) else {
        return model.ln_priors().iter().map(|d| softmax(d)).collect();
    };
    priors
        .into_iter()
        .zip(evidence)
        .map(|(mut v, e)| {
            v.iter_mut().zip(e).for_each(|(vj, ej)| *vj += ej);
            softmax_in_place(&mut v);
            v
        })
        .collect()
}

/// Eq. 3a with the variant switches of MODEL.md §14.2.
pub fn estimate_states(model: &GenerativeModel, input: &StepInput<'_>) -> Beliefs {
    let sizes = model.factor_sizes();
    let Some((priors, previous, last)) = log_state_priors(model, input) else {
        return model.ln_priors().iter().map(|d| softmax(d)).collect();
    };
    let transitions = model.transitions();
    let predicted: Option<Beliefs> = match model.options().likelihood_conditioning {
        LikelihoodConditioning::TrueProcessStates => None,
        LikelihoodConditioning::PosteriorMeanField => Some(
            (0..sizes.len())
                .map(|f| {
                    let mut out = vec![0.0; sizes[f]];
                    transitions[f].propagate(last, &previous[f], &mut out);
                    out
                })
                .collect(),
        ),
    };
    let mut state = input.process_state.to_vec();
    priors
        .into_iter()
        .enumerate()
        .map(|(f, mut v)| {
            for (j, vj) in v.iter_mut().enumerate() {
                state[f] = j;
                *vj += match &predicted {
                    None => log_likelihood_at(model, input.observations, &state),
                    Some(x) => expected_log_likelihood(model, input.observations, x, f, j),
                };
            }
            state[f] = input.process_state[f];
            softmax_in_place(&mut v);
            v
        })
        .collect()
}

/// `Σ_g ln A_g[o_g | state]`: the likelihood of the current observations at one state, also
/// used by the dyad's exchange resampling (MODEL.md §8 step 3).
pub fn log_likelihood_at(model: &GenerativeModel, observations: &[usize], state: &[usize]) -> f64 {
    model.likelihoods().iter().zip(observations).map(|(a, &o)| a.ln_prob(o, state)).sum()
}

/// `Σ_{s_{−f}} Π_{f'≠f} x_f'(s_f') Σ_g ln A_g[o_g | s_f = j, s_{−f}]`.
fn expected_log_likelihood(
    model: &GenerativeModel,
    observations: &[usize],
    beliefs: &Beliefs,
    f: usize,
    j: usize,
) -> f64 {
    let sizes = model.factor_sizes();
    let others: Vec<usize> = (0..sizes.len()).filter(|&i| i != f).collect();
    let count: usize = others.iter().map(|&i| sizes[i]).product();
    let mut state = vec![0; sizes.len()];
    state[f] = j;
    let mut total = 0.0;
    for flat in 0..count {
        let mut rest = flat;
        let mut weight = 1.0;
        for &i in others.iter().rev() {
            state[i] = rest % sizes[i];
            rest /= sizes[i];
            weight *= beliefs[i][state[i]];
        }
        total += weight * log_likelihood_at(model, observations, &state);
    }
    total
}

/// Policies consistent with the executed controls (MODEL.md §7.3 item 1).
pub fn allowed_policies(model: &GenerativeModel, input: &StepInput<'_>) -> Vec<usize> {
    let table = model.policies();
    let history = &input.history[..input.t.min(input.history.len())];
    (0..table.len())
        .filter(|&k| match (model.options().policy_filter, history.last()) {
            (_, None) => true,
            (PolicyFilter::LastActionOnly, Some(&a)) => table.action(k, history.len() - 1) == a,
            (PolicyFilter::RecedingHorizon, Some(_)) => true,
            (PolicyFilter::FullHistory, Some(_)) => {
                history.iter().enumerate().all(|(tau, &a)| table.action(k, tau) == a)
            }
        })
        .collect()
}

/// Eq. 3b-3c: `N` precision iterations from `γ = 0`, `b = α`. Returns the policy posterior of
/// the last iteration, the final precision and the precision after every iteration.
pub fn precision_iterations(model: &GenerativeModel, g: &[f64]) -> (Vec<f64>, f64, Vec<f64>) {
    let p = model.precision();
    let mut w = 0.0;
    let mut b = p.alpha;
    let mut pi = Vec::with_capacity(g.len());
    let mut trace = Vec::with_capacity(p.iterations);
    for _ in 0..p.iterations {
        pi.clear();
        pi.extend(g.iter().map(|&gk| w * gk));
        softmax_in_place(&mut pi);
        b = p.lambda * b + (1.0 - p.lambda) * (p.beta - dot(&pi, g));
        w = p.alpha / b;
        trace.push(w);
    }
    (pi, w, trace)
}
