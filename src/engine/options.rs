//! Variant switches of MODEL.md §14.2 that live in the engine. Defaults reproduce the authors'
//! code ("reference" variant); every other value is a documented deviation.

use serde::{Deserialize, Serialize};

/// Prior term of the state update (MODEL.md §7.2(a), §15 row 10).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StatePrior {
    /// `(ln B) · x` as the code does.
    #[default]
    LnBTimesX,
    /// `ln(B · x)`, the paper's Eq. 3a.
    LnOfBx,
}

/// What the likelihood term of the state update is conditioned on (MODEL.md §7.3 item 3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LikelihoodConditioning {
    /// The agent's private generative-process states of the other factors (the code).
    #[default]
    TrueProcessStates,
    /// Expectation under the predicted (prior) marginals of the other factors (the paper).
    PosteriorMeanField,
}

/// Which policies stay allowed after an action was taken (MODEL.md §7.3 item 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PolicyFilter {
    /// Consistent with the last executed joint action only (the code).
    #[default]
    LastActionOnly,
    /// Consistent with every executed joint action of the trial.
    FullHistory,
    /// No filter: the remaining part of every plan is re-scored from the current belief at
    /// every step, so a partner whose moves match no plan cannot freeze the agent
    /// (decision 0012).
    RecedingHorizon,
}

/// Terms of the expected free energy (MODEL.md §11.1, §15 row 14).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EfeTerms {
    /// Risk and ambiguity ("FE").
    #[default]
    Full,
    /// Risk only, the ambiguity term dropped ("KL", the no-epistemic control).
    RiskOnly,
}

/// Engine-level switches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EngineOptions {
    /// See [`StatePrior`].
    pub state_prior: StatePrior,
    /// See [`LikelihoodConditioning`].
    pub likelihood_conditioning: LikelihoodConditioning,
    /// See [`PolicyFilter`].
    pub policy_filter: PolicyFilter,
    /// See [`EfeTerms`].
    pub efe: EfeTerms,
}

/// Gamma-prior precision parameters (MODEL.md §5.4, §7.2(c)).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PrecisionParams {
    /// Shape α.
    pub alpha: f64,
    /// Rate β.
    pub beta: f64,
    /// Update rate λ.
    pub lambda: f64,
    /// Number of precision iterations per step.
    pub iterations: usize,
}

impl PrecisionParams {
    /// The reference values with the given α (64 white, 128 grey).
    pub fn reference(alpha: f64) -> Self {
        Self { alpha, beta: 4.0, lambda: 0.25, iterations: 8 }
    }
}
