//! Likelihood mappings `A_g` (paper Eq. 2, MODEL.md §4): `P(o_g | s)` for one outcome modality
//! over a factorised hidden state.
//!
//! The engine only talks to the [`Likelihood`] trait. [`DenseLikelihood`] stores a full tensor and
//! serves any model; structured models (the joint maze) implement the same trait with the sums of
//! MODEL.md §17.3 done in closed form.

use crate::engine::numeric::{ln_eps, P0};
use std::fmt::Debug;

/// One outcome modality's likelihood `A_g[o | s_1, …, s_F]`, already normalised.
pub trait Likelihood: Send + Sync + Debug {
    /// Number of outcomes of this modality.
    fn n_outcomes(&self) -> usize;

    /// `A_g[o | state]`.
    fn prob(&self, o: usize, state: &[usize]) -> f64;

    /// `ln(A_g[o | state] + 1e-16)`; implementations may serve it from a table.
    fn ln_prob(&self, o: usize, state: &[usize]) -> f64 {
        ln_eps(self.prob(o, state))
    }

    /// Predicted outcome under a mean-field belief: writes `q[o] = Σ_s A[o|s] Π_f x_f(s_f)` and
    /// returns `Σ_s HA(s) Π_f x_f(s_f)` with `HA(s) = Σ_o A ln A` (the negative expected
    /// ambiguity, ≤ 0).
    fn predict(&self, beliefs: &[&[f64]], q: &mut [f64]) -> f64;

    /// The column `A_g[· | state]`, used to sample observations from the generative process.
    fn column(&self, state: &[usize], out: &mut [f64]) {
        for (o, slot) in out.iter_mut().enumerate() {
            *slot = self.prob(o, state);
        }
    }

    /// Length of the summary this likelihood keeps of one factor's belief (0: none). The
    /// engine computes it once per distinct predicted belief of that factor and hands it to
    /// [`Likelihood::expected_terms`], so work that depends on one factor only is shared by
    /// every policy that predicts the same belief for it.
    fn summary_len(&self, _factor: usize) -> usize {
        0
    }

    /// Whether the summary of `factor` is a linear map of its belief (then the engine may
    /// update it in O(len) under a control that leaves the factor in place).
    fn summary_is_linear(&self, _factor: usize) -> bool {
        true
    }

    /// Writes the summary of belief `x` of `factor` (`out.len() == summary_len(factor)`).
    fn summarise(&self, _factor: usize, _x: &[f64], _out: &mut [f64]) {}

    /// The risk `Σ_o q (ln(q + 1e-16) − ln C)` and the negative ambiguity of the predicted
    /// outcome, from the predicted beliefs, their masses and summaries. `q` is scratch of
    /// length `n_outcomes`.
    fn expected_terms(&self, x: &Predicted<'_>, ln_c: &[f64], q: &mut [f64]) -> (f64, f64) {
        let neg_entropy = self.predict(x.beliefs, q);
        (risk_of(q, ln_c), neg_entropy)
    }
}

/// One step of one policy's prediction as the engine hands it to a likelihood: every
/// factor's predicted belief, its mass (`numeric::sum` of it, bit for bit what a likelihood
/// would compute) and this likelihood's summary of it (empty where none).
#[derive(Debug, Clone, Copy)]
pub struct Predicted<'a> {
    /// Predicted belief of every factor.
    pub beliefs: &'a [&'a [f64]],
    /// `numeric::sum` of every belief.
    pub masses: &'a [f64],
    /// [`Likelihood::summarise`] of every factor's belief.
    pub summaries: &'a [&'a [f64]],
}

/// `Σ_o q (ln(q + 1e-16) − ln C)`.
pub fn risk_of(q: &[f64], ln_c: &[f64]) -> f64 {
    q.iter().zip(ln_c).map(|(&qo, &c)| qo * (ln_eps(qo) - c)).sum()
}

/// A likelihood stored as a dense tensor over all joint states, for models without structure
/// to exploit (and as the ground truth structured ones are tested against).
#[derive(Debug, Clone)]
pub struct DenseLikelihood {
    n_outcomes: usize,
    sizes: Vec<usize>,
    n_states: usize,
    /// `a[o * n_states + flat(state)]`, first factor slowest.
    a: Vec<f64>,
    ln_a: Vec<f64>,
    neg_entropy: Vec<f64>,
}

impl DenseLikelihood {
    /// Builds from raw (unnormalised) entries `raw[o * n_states + flat(state)]`: adds `p0` and
    /// normalises every column, as MODEL.md §4.5.
    pub fn from_raw(n_outcomes: usize, sizes: &[usize], raw: &[f64]) -> Self {
        let n_states: usize = sizes.iter().product();
        assert_eq!(raw.len(), n_outcomes * n_states, "raw likelihood has the wrong size");
        let mut a = vec![0.0; raw.len()];
        for s in 0..n_states {
            let z: f64 = (0..n_outcomes).map(|o| raw[o * n_states + s] + P0).sum();
            for o in 0..n_outcomes {
                a[o * n_states + s] = (raw[o * n_states + s] + P0) / z;
            }
        }
        Self::from_normalised(n_outcomes, sizes, a)
    }

    /// Builds from an already normalised tensor.
    pub fn from_normalised(n_outcomes: usize, sizes: &[usize], a: Vec<f64>) -> Self {
        let n_states: usize = sizes.iter().product();
        let ln_a: Vec<f64> = a.iter().map(|&v| ln_eps(v)).collect();
        let neg_entropy = (0..n_states)
            .map(|s| (0..n_outcomes).map(|o| a[o * n_states + s] * ln_a[o * n_states + s]).sum())
            .collect();
        Self { n_outcomes, sizes: sizes.to_vec(), n_states, a, ln_a, neg_entropy }
    }

    fn flat(&self, state: &[usize]) -> usize {
        state.iter().zip(&self.sizes).fold(0, |acc, (&s, &n)| acc * n + s)
    }

    /// The normalised entries, `[o][flat state]`.
    pub fn entries(&self) -> &[f64] {
        &self.a
    }
}

impl Likelihood for DenseLikelihood {
    fn n_outcomes(&self) -> usize {
        self.n_outcomes
    }

    fn prob(&self, o: usize, state: &[usize]) -> f64 {
        self.a[o * self.n_states + self.flat(state)]
    }

    fn ln_prob(&self, o: usize, state: &[usize]) -> f64 {
        self.ln_a[o * self.n_states + self.flat(state)]
    }

    fn predict(&self, beliefs: &[&[f64]], q: &mut [f64]) -> f64 {
        // Weight of every joint state, first factor slowest.
        let mut weights = vec![1.0];
        for x in beliefs {
            let mut next = Vec::with_capacity(weights.len() * x.len());
            for &w in &weights {
                next.extend(x.iter().map(|&xi| w * xi));
            }
            weights = next;
        }
        for (o, slot) in q.iter_mut().enumerate() {
            let row = &self.a[o * self.n_states..(o + 1) * self.n_states];
            *slot = row.iter().zip(&weights).map(|(a, w)| a * w).sum();
        }
        self.neg_entropy.iter().zip(&weights).map(|(h, w)| h * w).sum()
    }
}
