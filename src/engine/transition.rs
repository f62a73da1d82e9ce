//! Transition mappings `B_f[u]` (MODEL.md §5.1): one hidden factor's dynamics under a control.

use crate::engine::numeric::{ln_eps, P0};
use std::fmt::Debug;

/// One factor's transition `B_f[u][to, from]`, already normalised.
pub trait Transition: Send + Sync + Debug {
    /// Number of states of the factor.
    fn size(&self) -> usize;
    /// `out = B_f[u] · x`.
    fn propagate(&self, action: usize, x: &[f64], out: &mut [f64]);
    /// `out = (ln B_f[u]) · x`: the reference's state prior (MODEL.md §7.2(a)).
    fn ln_prior(&self, action: usize, x: &[f64], out: &mut [f64]);
    /// The column `B_f[u][·, from]`, for sampling the generative process.
    fn column(&self, action: usize, from: usize, out: &mut [f64]);
    /// A key shared by controls that act identically on this factor (e.g. every joint action
    /// with the same own move): predicted beliefs depend only on the sequence of keys.
    fn control_key(&self, action: usize) -> usize {
        action
    }
    /// `Some((a, b))` when `B_f[u] x = a·x + b·(Σx)·1`, i.e. the control leaves every state
    /// in place up to the uniform leak (a wait); lets linear summaries be updated in O(1).
    fn identity_affine(&self, _action: usize) -> Option<(f64, f64)> {
        None
    }
}

/// A deterministic move table with the reference's `p0` leakage: `B[u][to, from]` is
/// `(1 + p0)/Z` when `to = dest[u][from]` and `p0/Z` otherwise, `Z = 1 + n·p0`.
#[derive(Debug, Clone)]
pub struct MoveTransition {
    n: usize,
    /// `dest[u * n + from]`.
    dest: Vec<u16>,
    on: f64,
    off: f64,
    ln_on: f64,
    ln_off: f64,
    /// `key[u]` = first control with the same destination row.
    key: Vec<usize>,
    identity: Vec<bool>,
}

impl MoveTransition {
    /// `dest[u][from]` = the state reached from `from` under control `u`.
    pub fn new(n: usize, dest: &[Vec<usize>]) -> Self {
        let z: f64 = (1.0 + P0) + (n as f64 - 1.0) * P0;
        let on = (1.0 + P0) / z;
        let off = P0 / z;
        let flat = dest
            .iter()
            .flat_map(|row| {
                assert_eq!(row.len(), n, "move table row has the wrong size");
                row.iter().map(|&d| d as u16)
            })
            .collect();
        let key = (0..dest.len()).map(|u| (0..=u).find(|&v| dest[v] == dest[u]).unwrap_or(u)).collect();
        let identity = dest.iter().map(|row| row.iter().enumerate().all(|(i, &d)| i == d)).collect();
        Self { n, dest: flat, on, off, ln_on: ln_eps(on), ln_off: ln_eps(off), key, identity }
    }

    /// A factor that never changes (the context factor, `B2 = I`).
    pub fn identity(n: usize, n_actions: usize) -> Self {
        Self::new(n, &vec![(0..n).collect(); n_actions])
    }

    /// Deterministic destination of `from` under `action`.
    pub fn destination(&self, action: usize, from: usize) -> usize {
        usize::from(self.dest[action * self.n + from])
    }

    /// `ln B` entry on and off the deterministic transition.
    pub fn ln_entries(&self) -> (f64, f64) {
        (self.ln_on, self.ln_off)
    }

    fn scatter(&self, action: usize, x: &[f64], out: &mut [f64], on: f64, off: f64) {
        let total: f64 = x.iter().sum();
        out.iter_mut().for_each(|v| *v = 0.0);
        let dest = &self.dest[action * self.n..(action + 1) * self.n];
        for (&d, &xi) in dest.iter().zip(x) {
            out[usize::from(d)] += xi;
        }
        let base = off * total;
        for v in out.iter_mut() {
            *v = base + (on - off) * *v;
        }
    }
}

impl Transition for MoveTransition {
    fn size(&self) -> usize {
        self.n
    }

    fn propagate(&self, action: usize, x: &[f64], out: &mut [f64]) {
        self.scatter(action, x, out, self.on, self.off);
    }

    fn ln_prior(&self, action: usize, x: &[f64], out: &mut [f64]) {
        self.scatter(action, x, out, self.ln_on, self.ln_off);
    }

    fn column(&self, action: usize, from: usize, out: &mut [f64]) {
        let d = self.destination(action, from);
        for (i, v) in out.iter_mut().enumerate() {
            *v = if i == d { self.on } else { self.off };
        }
    }

    fn control_key(&self, action: usize) -> usize {
        self.key[action]
    }

    fn identity_affine(&self, action: usize) -> Option<(f64, f64)> {
        self.identity[action].then_some((self.on - self.off, self.off))
    }
}
