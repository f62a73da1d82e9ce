//! A factorised discrete POMDP generative model (paper Eq. 1-2, MODEL.md §2).

use super::likelihood::Likelihood;
use super::options::{EngineOptions, PrecisionParams};
use super::policy::PolicyTable;
use super::transition::Transition;
use crate::error::ModelError;
use std::sync::Arc;

/// Everything one agent's inference step reads: `A`, `B`, `ln C`, `ln D`, the policy library
/// and the precision prior, checked for consistency. A clone shares the likelihoods and
/// transitions (they never change) and owns the rest.
#[derive(Debug, Clone)]
pub struct GenerativeModel {
    parts: ModelParts,
}

/// The parts of a [`GenerativeModel`], checked for consistency by [`GenerativeModel::new`].
#[derive(Debug, Clone)]
pub struct ModelParts {
    /// Number of states of every hidden factor.
    pub factor_sizes: Vec<usize>,
    /// `A_g`, one per outcome modality.
    pub likelihoods: Vec<Arc<dyn Likelihood>>,
    /// `B_f`, one per hidden factor.
    pub transitions: Vec<Arc<dyn Transition>>,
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

fn check_precision(p: &PrecisionParams) -> Result<(), ModelError> {
    if p.alpha > 0.0 && p.beta > 0.0 && (0.0..=1.0).contains(&p.lambda) {
        Ok(())
    } else {
        Err(ModelError::Invalid("precision needs α > 0, β > 0, 0 ≤ λ ≤ 1".into()))
    }
}

impl GenerativeModel {
    /// Validates sizes and assembles the model.
    pub fn new(parts: ModelParts) -> Result<Self, ModelError> {
        let p = &parts;
        if p.transitions.len() != p.factor_sizes.len() || p.ln_priors.len() != p.factor_sizes.len() {
            return Err(ModelError::Invalid("one transition and one prior per factor".into()));
        }
        for (f, (b, d)) in p.transitions.iter().zip(&p.ln_priors).enumerate() {
            if b.size() != p.factor_sizes[f] || d.len() != p.factor_sizes[f] {
                return Err(ModelError::Invalid(format!("factor {f}: size mismatch")));
            }
        }
        if p.ln_preferences.len() != p.likelihoods.len() {
            return Err(ModelError::Invalid("one preference vector per modality".into()));
        }
        for (g, (a, c)) in p.likelihoods.iter().zip(&p.ln_preferences).enumerate() {
            if a.n_outcomes() != c.len() {
                return Err(ModelError::Invalid(format!("modality {g}: size mismatch")));
            }
        }
        if p.default_action >= p.n_actions {
            return Err(ModelError::Invalid("default action out of range".into()));
        }
        check_precision(&p.precision)?;
        Ok(Self { parts })
    }

    /// Sizes of the hidden factors.
    pub fn factor_sizes(&self) -> &[usize] {
        &self.parts.factor_sizes
    }
    /// `A_g`.
    pub fn likelihoods(&self) -> &[Arc<dyn Likelihood>] {
        &self.parts.likelihoods
    }
    /// `B_f`.
    pub fn transitions(&self) -> &[Arc<dyn Transition>] {
        &self.parts.transitions
    }
    /// `ln C_g`.
    pub fn ln_preferences(&self) -> &[Vec<f64>] {
        &self.parts.ln_preferences
    }
    /// `ln D_f`.
    pub fn ln_priors(&self) -> &[Vec<f64>] {
        &self.parts.ln_priors
    }
    /// Replaces the precision prior (a fit's parameters α, β, λ; the tables do not read it).
    pub fn set_precision(&mut self, precision: PrecisionParams) -> Result<(), ModelError> {
        check_precision(&precision)?;
        self.parts.precision = precision;
        Ok(())
    }
    /// Replaces `ln D_f` of one factor (the context prior changes every trial, MODEL.md §9.1).
    pub fn set_ln_prior(&mut self, factor: usize, ln_prior: Vec<f64>) -> Result<(), ModelError> {
        if self.parts.factor_sizes.get(factor) != Some(&ln_prior.len()) {
            return Err(ModelError::Invalid(format!("prior of factor {factor} has the wrong size")));
        }
        self.parts.ln_priors[factor] = ln_prior;
        Ok(())
    }
    /// Policy library.
    pub fn policies(&self) -> &PolicyTable {
        &self.parts.policies
    }
    /// Number of controls.
    pub fn n_actions(&self) -> usize {
        self.parts.n_actions
    }
    /// Control emitted when no policy is allowed.
    pub fn default_action(&self) -> usize {
        self.parts.default_action
    }
    /// Precision prior.
    pub fn precision(&self) -> PrecisionParams {
        self.parts.precision
    }
    /// Variant switches.
    pub fn options(&self) -> EngineOptions {
        self.parts.options
    }
}
