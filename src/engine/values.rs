//! The values one decision step passes between its stages: beliefs (Eq. 3a) into the policy
//! evaluation (Eq. 4), policy values into the precision and policy posterior (Eq. 3b-3c).

/// Per-factor categorical beliefs (posterior marginals `X_f`).
pub type Beliefs = Vec<Vec<f64>>;

/// Value of one policy: `g = −(risk + ambiguity)`; larger is better.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PolicyValue {
    /// `G_π` (= −EFE).
    pub g: f64,
    /// Summed risk `Σ_τ Σ_g KL-like term Σ_o q (ln q − ln C)`.
    pub risk: f64,
    /// Summed expected ambiguity that entered `g` (zero in the risk-only variant).
    pub ambiguity: f64,
}
