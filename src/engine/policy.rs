//! Policy libraries: sequences of control indices, one per time step (paper §III-B).

use crate::error::ModelError;

/// `K` policies of horizon `T`, each a list of control indices, plus the policy's stable
/// identifier (the paper's original policy number, 1-based).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PolicyTable {
    horizon: usize,
    actions: Vec<Vec<usize>>,
    ids: Vec<u16>,
}

impl PolicyTable {
    /// Validates that every policy has `horizon` controls below `n_actions`.
    pub fn new(actions: Vec<Vec<usize>>, ids: Vec<u16>, n_actions: usize) -> Result<Self, ModelError> {
        let horizon = actions.first().map_or(0, Vec::len);
        if actions.is_empty() || horizon == 0 {
            return Err(ModelError::Invalid("a policy table needs at least one non-empty policy".into()));
        }
        if ids.len() != actions.len() {
            return Err(ModelError::Invalid("one identifier per policy is required".into()));
        }
        for (k, p) in actions.iter().enumerate() {
            if p.len() != horizon {
                return Err(ModelError::Invalid(format!(
                    "policy {} has {} steps, expected {horizon}",
                    ids[k],
                    p.len()
                )));
            }
            if let Some(&bad) = p.iter().find(|&&u| u >= n_actions) {
                return Err(ModelError::Invalid(format!(
                    "policy {} uses control {bad}, only {n_actions} exist",
                    ids[k]
                )));
            }
        }
        Ok(Self { horizon, actions, ids })
    }

    /// Planning horizon `T`.
    pub fn horizon(&self) -> usize {
        self.horizon
    }

    /// Number of policies `K`.
    pub fn len(&self) -> usize {
        self.actions.len()
    }

    /// Never true for a validated table.
    pub fn is_empty(&self) -> bool {
        self.actions.is_empty()
    }

    /// Control of policy `k` (0-based index) at step `t` (0-based).
    pub fn action(&self, k: usize, t: usize) -> usize {
        self.actions[k][t]
    }

    /// The whole control sequence of policy `k`.
    pub fn sequence(&self, k: usize) -> &[usize] {
        &self.actions[k]
    }

    /// Stable identifier (original number) of policy `k`.
    pub fn id(&self, k: usize) -> u16 {
        self.ids[k]
    }

    /// Index of the policy with identifier `id`.
    pub fn index_of(&self, id: u16) -> Option<usize> {
        self.ids.iter().position(|&i| i == id)
    }
}
