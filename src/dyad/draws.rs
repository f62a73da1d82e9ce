//! Sources of every random draw of a run (MODEL.md §11.3), and the layout that says which
//! stream draws what (decision 0002). The layout is written here once; the offline loop and
//! the nodes run the same protocol machines over it, so their draws are the same.
//!
//! The simulation never calls an RNG directly: it asks a [`DrawSource`] for each categorical or
//! uniform draw, naming what it is for. [`SeededDraws`] answers from the seeded ChaCha20 stream
//! of its owner; the trace replay answers with the draws recorded from the authors' code.

use crate::engine::numeric::first_index_below_cumsum;
use crate::error::SimError;
use crate::maze::Seat;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha20Rng;

/// Answers the draws of a run, in the reference's order.
pub trait DrawSource {
    /// Called before run `run` (1-based) starts.
    fn begin_run(&mut self, _run: usize) -> Result<(), SimError> {
        Ok(())
    }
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

/// Who owns a random stream, and so which process draws from it (decision 0002, 0010):
/// - the **world** draws every seat's next own position (state factor 0) and own-position
///   observation (modality 0), in seat order, after all actions of a step are in;
/// - each **seat**'s agent draws everything private to it: follower goal, exchange resample,
///   action, the other factors and modalities, and its failure-reset uniform.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Stream {
    /// The world's stream.
    World,
    /// One agent's stream.
    Seat(Seat),
}

/// Factor 0 and modality 0 of a maze agent: its own position, which the world owns.
const OWN_POSITION: usize = 0;

impl Stream {
    /// The stream a process-state draw of `factor` for `seat` comes from.
    pub fn of_state(seat: Seat, factor: usize) -> Stream {
        if factor == OWN_POSITION {
            Stream::World
        } else {
            Stream::Seat(seat)
        }
    }

    /// The stream an observation draw of `modality` for `seat` comes from.
    pub fn of_observation(seat: Seat, modality: usize) -> Stream {
        if modality == OWN_POSITION {
            Stream::World
        } else {
            Stream::Seat(seat)
        }
    }

    /// `k` of the stream number `3·run + k`: 0 world, 1 + the seat's index for agents.
    fn offset(self) -> u64 {
        match self {
            Stream::World => 0,
            Stream::Seat(s) => 1 + s.index() as u64,
        }
    }

    fn name(self) -> String {
        match self {
            Stream::World => "the world".into(),
            Stream::Seat(s) => format!("the {s} agent"),
        }
    }
}

/// The ChaCha20 stream of run `run` for `owner`: key `SeedableRng::seed_from_u64(seed)`,
/// stream number `3·run + k` (k = 0 world, 1 white, 2 grey).
pub fn stream(seed: u64, run: u64, owner: Stream) -> ChaCha20Rng {
    let mut rng = ChaCha20Rng::seed_from_u64(seed);
    rng.set_stream(run.wrapping_mul(3).wrapping_add(owner.offset()));
    rng
}

/// The reference's categorical draw from one uniform (rounding can leave Σp a hair below `r`:
/// then the last index with mass).
pub fn categorical(rng: &mut ChaCha20Rng, p: &[f64]) -> usize {
    let r: f64 = rng.random();
    first_index_below_cumsum(p, r).or_else(|| p.iter().rposition(|&v| v > 0.0)).unwrap_or(0)
}

/// The seeded stream of one owner. A run's draws are reproducible whatever the number of
/// threads or processes: run `r` uses stream `3·r + k` of the seed ([`stream`]). A categorical
/// draw takes one uniform `r` in [0, 1) and returns the first index with `r < cumsum(p)`, like
/// the reference. A draw that belongs to another owner is an error: it would mean the protocol
/// drew it in the wrong process.
#[derive(Debug, Clone)]
pub struct SeededDraws {
    seed: u64,
    owner: Stream,
    rng: ChaCha20Rng,
}

impl SeededDraws {
    /// `owner`'s stream of `seed`, at run 1 until [`DrawSource::begin_run`] says otherwise.
    pub fn new(seed: u64, owner: Stream) -> Self {
        Self { seed, owner, rng: stream(seed, 1, owner) }
    }

    fn rng(&mut self, wanted: Stream) -> Result<&mut ChaCha20Rng, SimError> {
        if wanted != self.owner {
            return Err(SimError::Draw(format!("{} draws this, not {}", wanted.name(), self.owner.name())));
        }
        Ok(&mut self.rng)
    }
}

impl DrawSource for SeededDraws {
    fn begin_run(&mut self, run: usize) -> Result<(), SimError> {
        self.rng = stream(self.seed, run as u64, self.owner);
        Ok(())
    }
    fn goal(&mut self, seat: Seat, belief: &[f64]) -> Result<usize, SimError> {
        Ok(categorical(self.rng(Stream::Seat(seat))?, belief))
    }
    fn exchange(&mut self, seat: Seat, _t: usize, p: &[f64]) -> Result<usize, SimError> {
        Ok(categorical(self.rng(Stream::Seat(seat))?, p))
    }
    fn action(&mut self, seat: Seat, _t: usize, p: &[f64], default: usize) -> Result<usize, SimError> {
        let r: f64 = self.rng(Stream::Seat(seat))?.random();
        Ok(first_index_below_cumsum(p, r).unwrap_or(default))
    }
    fn state(&mut self, seat: Seat, _t: usize, factor: usize, p: &[f64]) -> Result<usize, SimError> {
        Ok(categorical(self.rng(Stream::of_state(seat, factor))?, p))
    }
    fn observation(&mut self, seat: Seat, _t: usize, modality: usize, p: &[f64]) -> Result<usize, SimError> {
        Ok(categorical(self.rng(Stream::of_observation(seat, modality))?, p))
    }
    fn reset_uniform(&mut self, seat: Seat) -> Result<f64, SimError> {
        Ok(self.rng(Stream::Seat(seat))?.random())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_owner_draws_only_its_own_stream() {
        let mut world = SeededDraws::new(5, Stream::World);
        let p = [0.25; 4];
        assert!(world.state(Seat::Grey, 0, 0, &p).is_ok());
        assert!(world.observation(Seat::White, 0, 0, &p).is_ok());
        let e = world.action(Seat::White, 0, &p, 0).unwrap_err().to_string();
        assert!(e.contains("white agent") && e.contains("not the world"), "{e}");
        let mut grey = SeededDraws::new(5, Stream::Seat(Seat::Grey));
        assert!(grey.state(Seat::Grey, 0, 1, &p).is_ok());
        assert!(grey.state(Seat::Grey, 0, 0, &p).is_err(), "the world owns positions");
        assert!(grey.goal(Seat::White, &p).is_err(), "another seat's stream");
    }

    #[test]
    fn a_run_selects_stream_three_run_plus_owner() {
        let mut draws = SeededDraws::new(9, Stream::Seat(Seat::White));
        draws.begin_run(4).unwrap();
        let mut expected = ChaCha20Rng::seed_from_u64(9);
        expected.set_stream(3 * 4 + 1);
        let r: f64 = expected.random();
        assert_eq!(draws.reset_uniform(Seat::White).unwrap(), r);
    }
}
