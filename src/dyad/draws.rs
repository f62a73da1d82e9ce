//! Sources of every random draw of a run (MODEL.md §11.3).
//!
//! The simulation never calls an RNG directly: it asks a [`DrawSource`] for each categorical or
//! uniform draw, naming what it is for. [`SeededDraws`] answers from a seeded ChaCha20 stream;
//! the trace replay answers with the draws recorded from the authors' code.

use crate::error::SimError;
use crate::maze::Seat;
use crate::numeric::first_index_below_cumsum;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha20Rng;

/// Answers the draws of a run, in the reference's order.
pub trait DrawSource {
    /// Called before trial `trial` (1-based) starts.
    fn begin_trial(&mut self, _trial: usize) -> Result<(), SimError> {
        Ok(())
    }
    /// A follower's goal on a rebuild trial: a context index drawn from its belief.
    fn goal(&mut self, seat: Seat, belief: &[f64]) -> Result<usize, SimError>;
    /// The exchange's resample of the receiver's private "true" other position (step `t`,
    /// 0-based), from distribution `p`.
    fn exchange(&mut self, seat: Seat, t: usize, p: &[f64]) -> Result<usize, SimError>;
    /// The joint action at step `t` from the action marginal `p`; `default` when `p` has no
    /// mass at the drawn point.
    fn action(&mut self, seat: Seat, t: usize, p: &[f64], default: usize) -> Result<usize, SimError>;
    /// The generative process's next state of `factor`.
    fn state(&mut self, seat: Seat, t: usize, factor: usize, p: &[f64]) -> Result<usize, SimError>;
    /// The generative process's next observation of `modality`.
    fn observation(&mut self, seat: Seat, t: usize, modality: usize, p: &[f64]) -> Result<usize, SimError>;
    /// The two uniforms drawn after a failed trial (follower resets).
    fn reset_uniforms(&mut self) -> Result<[f64; 2], SimError>;
}

/// Every draw from one ChaCha20 stream: key from `seed` (via `SeedableRng::seed_from_u64`),
/// stream number = run number, so runs are independent and reproducible whatever the number
/// of threads. A categorical draw takes one uniform `r` in [0, 1) and returns the first index
/// with `r < cumsum(p)`, like the reference.
#[derive(Debug, Clone)]
pub struct SeededDraws {
    rng: ChaCha20Rng,
}

impl SeededDraws {
    /// The stream for run `run` of a batch seeded with `seed`.
    pub fn new(seed: u64, run: u64) -> Self {
        let mut rng = ChaCha20Rng::seed_from_u64(seed);
        rng.set_stream(run);
        Self { rng }
    }

    fn categorical(&mut self, p: &[f64]) -> usize {
        let r: f64 = self.rng.random();
        // Rounding can leave Σp a hair below r; fall back to the last index with mass.
        first_index_below_cumsum(p, r)
            .or_else(|| p.iter().rposition(|&v| v > 0.0))
            .unwrap_or(0)
    }
}

impl DrawSource for SeededDraws {
    fn goal(&mut self, _seat: Seat, belief: &[f64]) -> Result<usize, SimError> {
        Ok(self.categorical(belief))
    }
    fn exchange(&mut self, _seat: Seat, _t: usize, p: &[f64]) -> Result<usize, SimError> {
        Ok(self.categorical(p))
    }
    fn action(&mut self, _seat: Seat, _t: usize, p: &[f64], default: usize) -> Result<usize, SimError> {
        let r: f64 = self.rng.random();
        Ok(first_index_below_cumsum(p, r).unwrap_or(default))
    }
    fn state(&mut self, _seat: Seat, _t: usize, _factor: usize, p: &[f64]) -> Result<usize, SimError> {
        Ok(self.categorical(p))
    }
    fn observation(&mut self, _seat: Seat, _t: usize, _m: usize, p: &[f64]) -> Result<usize, SimError> {
        Ok(self.categorical(p))
    }
    fn reset_uniforms(&mut self) -> Result<[f64; 2], SimError> {
        Ok([self.rng.random(), self.rng.random()])
    }
}
