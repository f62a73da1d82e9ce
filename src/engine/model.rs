//! A factorised discrete POMDP generative model (paper Eq. 1-2, MODEL.md §2).

use super::likelihood::Likelihood;
use super::options::{EngineOptions, PrecisionParams};
use super::policy::PolicyTable;
use super::transition::Transition;
use crate::error::ModelError;

/// Everything one agent's inference step reads: `A`, `B`, `ln C`, `ln D`, the policy library
/// and the precision prior.
#[derive(Debug)]
pub struct GenerativeModel {
    factor_sizes: Vec<usize>,
    likelihoods: Vec<Box<dyn Likelihood>>,
    transitions: Vec<Box<dyn Transition>>,
    ln_preferences: Vec<Vec<f64>>,
    ln_priors: Vec<Vec<f64>>,
    policies: PolicyTable,
    n_actions: usize,
    default_action: usize,
    /// Precision prior (α, β, λ, iterations).
    pub precision: PrecisionParams,
    /// Variant switches.
    pub options: EngineOptions,
}

/// The parts of a [`GenerativeModel`], checked for consistency by [`GenerativeModel::new`].
#[derive(Debug)]
pub struct ModelParts {
    /// Number of states of every hidden factor.
    pub factor_sizes: Vec<usize>,
    /// `A_g`, one per outcome modality.
    pub likelihoods: Vec<Box<dyn Likelihood>>,
    /// `B_f`, one per hidden factor.
    pub transitions: Vec<Box<dyn Transition>>,
    /// `ln C_g`, one vector per modality.
    pub ln_preferences: Vec<Vec<f64>>,
    /// `ln D_f`, one vector per factor.
    pub ln_priors: Vec<Vec<f64>>,
    /// Policy library.
    pub policies: PolicyTable,
    /// Number of controls (joint actions).
    pub n_actions: usize,
    /// Control emitted when no policy is allowed (the all-wait joint action).
    pub default_action: usize,
    /// Precision prior.
    pub precision: PrecisionParams,
    /// Variant switches.
    pub options: EngineOptions,
}

impl GenerativeModel {
    /// Validates sizes and assembles the model.
    pub fn new(parts: ModelParts) -> Result<Self, ModelError> {
        let ModelParts {
            factor_sizes,
            likelihoods,
            transitions,
            ln_preferences,
            ln_priors,
            policies,
            n_actions,
            default_action,
            precision,
            options,
        } = parts;
        if transitions.len() != factor_sizes.len() || ln_priors.len() != factor_sizes.len() {
            return Err(ModelError::Invalid("one transition and one prior per factor".into()));
        }
        for (f, (b, d)) in transitions.iter().zip(&ln_priors).enumerate() {
            if b.size() != factor_sizes[f] || d.len() != factor_sizes[f] {
                return Err(ModelError::Invalid(format!("factor {f}: size mismatch")));
            }
        }
        if ln_preferences.len() != likelihoods.len() {
            return Err(ModelError::Invalid("one preference vector per modality".into()));
        }
        for (g, (a, c)) in likelihoods.iter().zip(&ln_preferences).enumerate() {
            if a.n_outcomes() != c.len() {
                return Err(ModelError::Invalid(format!("modality {g}: size mismatch")));
            }
        }
        if default_action >= n_actions {
            return Err(ModelError::Invalid("default action out of range".into()));
        }
        if !(precision.alpha > 0.0 && precision.beta > 0.0 && (0.0..=1.0).contains(&precision.lambda))
        {
            return Err(ModelError::Invalid("precision needs α > 0, β > 0, 0 ≤ λ ≤ 1".into()));
        }
        Ok(Self {
            factor_sizes,
            likelihoods,
            transitions,
            ln_preferences,
            ln_priors,
            policies,
            n_actions,
            default_action,
            precision,
            options,
        })
    }

    /// Sizes of the hidden factors.
    pub fn factor_sizes(&self) -> &[usize] {
        &self.factor_sizes
    }
    /// `A_g`.
    pub fn likelihoods(&self) -> &[Box<dyn Likelihood>] {
        &self.likelihoods
    }
    /// `B_f`.
    pub fn transitions(&self) -> &[Box<dyn Transition>] {
        &self.transitions
    }
    /// `ln C_g`.
    pub fn ln_preferences(&self) -> &[Vec<f64>] {
        &self.ln_preferences
    }
    /// `ln D_f`.
    pub fn ln_priors(&self) -> &[Vec<f64>] {
        &self.ln_priors
    }
    /// Replaces `ln D_f` of one factor (the context prior changes every trial, MODEL.md §9.1).
    pub fn set_ln_prior(&mut self, factor: usize, ln_prior: Vec<f64>) -> Result<(), ModelError> {
        if ln_prior.len() != self.factor_sizes[factor] {
            return Err(ModelError::Invalid(format!("prior of factor {factor} has the wrong size")));
        }
        self.ln_priors[factor] = ln_prior;
        Ok(())
    }
    /// Policy library.
    pub fn policies(&self) -> &PolicyTable {
        &self.policies
    }
    /// Number of controls.
    pub fn n_actions(&self) -> usize {
        self.n_actions
    }
    /// Control emitted when no policy is allowed.
    pub fn default_action(&self) -> usize {
        self.default_action
    }
}
