//! The checked values the lock-step protocol exchanges (decision 0010). They mirror the wire
//! messages of `msg/`, but every value in them is valid for the session: cells are cells of
//! the maze, moves are moves, one entry per seat, run/trial/step within the schedule.
//! `interface::boundary` is the only place wire messages become these values.

use crate::dyad::TrialResult;
use crate::maze::{Cell, Move, Seat};
use std::fmt;

/// A trial of a session: run and trial, both 1-based.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct TrialKey {
    /// Run, 1-based.
    pub run: u32,
    /// Trial within the run, 1-based.
    pub trial: u32,
}

impl TrialKey {
    /// Run `run`, trial `trial`.
    pub const fn new(run: u32, trial: u32) -> Self {
        Self { run, trial }
    }
}

impl fmt::Display for TrialKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "run {} trial {}", self.run, self.trial)
    }
}

/// A step of a trial: the lock-step's unit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct StepKey {
    /// The trial.
    pub trial: TrialKey,
    /// Step, 1-based.
    pub step: u32,
}

impl fmt::Display for StepKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} step {}", self.trial, self.step)
    }
}

/// What the world shows every seat at the start of a step.
#[derive(Debug, Clone, PartialEq)]
pub struct StepState {
    /// Run, trial and step.
    pub key: StepKey,
    /// Authoritative cell of every seat.
    pub cells: Vec<Cell>,
    /// Every seat's own-position observation (a sample of A1).
    pub observed: Vec<Cell>,
    /// The move every seat executed at the previous step; `None` at step 1.
    pub last_moves: Vec<Option<Move>>,
}

/// One seat's answer to a step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SeatAction {
    /// Who.
    pub seat: Seat,
    /// Which step it answers.
    pub key: StepKey,
    /// The move.
    pub r#move: Move,
    /// The partner's move in the joint action the seat sampled, if it predicts one.
    pub predicted_other: Option<Move>,
}

/// Who sent an action: its DDS writer's GUID over the wire, [`Origin::LOCAL`] in one process.
/// The world binds each seat to the origin that took it (issue 9).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Origin(pub [u8; 16]);

impl Origin {
    /// Every seat of an offline run.
    pub const LOCAL: Origin = Origin([0; 16]);
}

/// Why a trial failed besides missing the joint goal.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum FailReason {
    /// These seats did not answer within the step's time limit.
    Timeout(Vec<Seat>),
    /// A reason given by a world of another kind, as it was written.
    Other(String),
}

impl fmt::Display for FailReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FailReason::Timeout(seats) => {
                let names: Vec<&str> = seats.iter().map(|s| s.name()).collect();
                write!(f, "timeout: {}", names.join(", "))
            }
            FailReason::Other(text) => f.write_str(text),
        }
    }
}

/// How a trial ended, as the world announces it.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialEnd {
    /// The trial.
    pub key: TrialKey,
    /// Joint goal reached, or failure.
    pub result: TrialResult,
    /// Steps executed.
    pub steps: usize,
    /// Final cell of every seat.
    pub final_cells: Vec<Cell>,
    /// Set when the trial failed for another reason than the goal test.
    pub reason: Option<FailReason>,
}
