//! What one seat saw and did in a recorded session: the world's states and outcomes in trial
//! and step order, and the seat's executed move at each step it answered. Pure: the bag layer
//! decodes the messages (`bag::seat_trials`) and hands them here.

use crate::maze::{Move, Seat};
use crate::protocol::{SeatInput, StepKey, StepState, TrialEnd, TrialKey};
use std::collections::BTreeMap;

/// One recorded trial as the seat lived it.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordedTrial {
    /// The trial.
    pub key: TrialKey,
    /// The world's states, steps 1, 2, … in order.
    pub states: Vec<StepState>,
    /// The world's outcome.
    pub end: TrialEnd,
    /// The seat's executed move at each step it answered (a seat that timed out has none at
    /// its last step).
    pub moves: BTreeMap<u32, Move>,
}

/// Every trial of one seat that a fit can use.
#[derive(Debug, Clone, PartialEq)]
pub struct SeatRecord {
    /// The seat.
    pub seat: Seat,
    /// The trials, in run and trial order, each run's from trial 1 without a gap.
    pub trials: Vec<RecordedTrial>,
    /// Recorded trials left out: after a gap in a run (a missing or incomplete trial), the
    /// agent's beliefs carried over from trial to trial would not be the seat's.
    pub left_out: usize,
}

impl SeatRecord {
    /// Keeps, per run, the trials from trial 1 up to the first one that is missing or
    /// incomplete (states not 1..=n, or no outcome); `trials` may come in any order.
    pub fn new(seat: Seat, trials: Vec<RecordedTrial>) -> Self {
        let mut by_key: BTreeMap<TrialKey, RecordedTrial> = BTreeMap::new();
        for t in trials {
            by_key.insert(t.key, t);
        }
        let total = by_key.len();
        let mut kept = Vec::new();
        let mut next = TrialKey::new(0, 0);
        for (key, trial) in by_key {
            let expected = if key.run == next.run { next.trial } else { 1 };
            let complete = trial.states.iter().enumerate().all(|(i, s)| s.key.step as usize == i + 1);
            if key.trial == expected && complete && !trial.states.is_empty() {
                next = TrialKey::new(key.run, key.trial + 1);
                kept.push(trial);
            } else if key.run != next.run {
                // A run whose trial 1 is missing: nothing of it is kept.
                next = TrialKey::new(key.run, u32::MAX);
            }
        }
        let left_out = total - kept.len();
        Self { seat, trials: kept, left_out }
    }

    /// What the seat received, in order: each trial's states, then its outcome.
    pub fn inputs(&self) -> impl Iterator<Item = SeatInput> + '_ {
        self.trials.iter().flat_map(|t| {
            t.states.iter().cloned().map(SeatInput::State).chain(std::iter::once(SeatInput::End(t.end.clone())))
        })
    }

    /// The seat's moves by step.
    pub fn moves(&self) -> BTreeMap<StepKey, Move> {
        self.trials
            .iter()
            .flat_map(|t| t.moves.iter().map(move |(&step, &m)| (StepKey { trial: t.key, step }, m)))
            .collect()
    }

    /// The number of moves a fit scores.
    pub fn n_moves(&self) -> usize {
        self.trials.iter().map(|t| t.moves.len()).sum()
    }
}
