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
    /// The uniform an agent draws after a failed trial (a follower resets above 0.7).
    fn reset_uniform(&mut self, seat: Seat) -> Result<f64, SimError>;
}

/// Seeded draws split by owner, so that a distributed run (world node + agent nodes) can make
/// exactly the same draws as an offline one:
/// - the **world** stream draws every agent's next own position (`state`, factor 0) and
///   own-position observation (`observation`, modality 0), in seat order;
/// - each **agent** stream draws everything private to that agent: follower goal, exchange
///   resample, action, the other factors and modalities, and its failure-reset uniform.
///
/// Streams are ChaCha20 with key `SeedableRng::seed_from_u64(seed)` and stream number
/// `3·run + k` (k = 0 world, 1 white, 2 grey). Runs are independent and reproducible whatever the
/// number of threads. A categorical draw takes one uniform `r` in [0, 1) and returns the first
/// index with `r < cumsum(p)`, like the reference.
#[derive(Debug, Clone)]
pub struct SeededDraws {
    world: ChaCha20Rng,
    agents: [ChaCha20Rng; 2],
}

/// The ChaCha20 stream of run `run` for owner `k` (0 world, 1 white, 2 grey).
pub fn stream(seed: u64, run: u64, k: u64) -> ChaCha20Rng {
    let mut rng = ChaCha20Rng::seed_from_u64(seed);
    rng.set_stream(run.wrapping_mul(3).wrapping_add(k));
    rng
}

/// The reference's categorical draw from one uniform (rounding can leave Σp a hair below `r`:
/// then the last index with mass).
pub fn categorical(rng: &mut ChaCha20Rng, p: &[f64]) -> usize {
    let r: f64 = rng.random();
    first_index_below_cumsum(p, r).or_else(|| p.iter().rposition(|&v| v > 0.0)).unwrap_or(0)
}

impl SeededDraws {
    /// The streams of run `run` of a batch seeded with `seed`.
    pub fn new(seed: u64, run: u64) -> Self {
        Self { world: stream(seed, run, 0), agents: [stream(seed, run, 1), stream(seed, run, 2)] }
    }

    fn agent(&mut self, seat: Seat) -> &mut ChaCha20Rng {
        &mut self.agents[seat.index()]
    }
}

impl DrawSource for SeededDraws {
    fn goal(&mut self, seat: Seat, belief: &[f64]) -> Result<usize, SimError> {
        Ok(categorical(self.agent(seat), belief))
    }
    fn exchange(&mut self, seat: Seat, _t: usize, p: &[f64]) -> Result<usize, SimError> {
        Ok(categorical(self.agent(seat), p))
    }
    fn action(&mut self, seat: Seat, _t: usize, p: &[f64], default: usize) -> Result<usize, SimError> {
        let r: f64 = self.agent(seat).random();
        Ok(first_index_below_cumsum(p, r).unwrap_or(default))
    }
    fn state(&mut self, seat: Seat, _t: usize, factor: usize, p: &[f64]) -> Result<usize, SimError> {
        let rng = if factor == OWN_POSITION { &mut self.world } else { self.agent(seat) };
        Ok(categorical(rng, p))
    }
    fn observation(&mut self, seat: Seat, _t: usize, modality: usize, p: &[f64]) -> Result<usize, SimError> {
        let rng = if modality == OWN_POSITION { &mut self.world } else { self.agent(seat) };
        Ok(categorical(rng, p))
    }
    fn reset_uniform(&mut self, seat: Seat) -> Result<f64, SimError> {
        Ok(self.agent(seat).random())
    }
}

/// Factor 0 and modality 0 of a maze agent: its own position, which the world owns.
const OWN_POSITION: usize = 0;
