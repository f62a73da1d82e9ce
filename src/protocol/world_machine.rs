//! The world side of the lock-step (decision 0010), without I/O or clocks: show a state,
//! collect one valid action per seat, move everyone, and at the end of a trial announce the
//! outcome and show the next trial's first state. A driver publishes what it returns, feeds
//! it the actions it receives and tells it when a step's time limit has passed.

use super::messages::{FailReason, Origin, SeatAction, StepKey, StepState, TrialEnd, TrialKey};
use crate::dyad::world::World;
use crate::dyad::{DrawSource, Experiment, TrialResult};
use crate::error::SimError;
use crate::maze::{Cell, Move, Seat};

/// What the driver is to do next.
#[derive(Debug, Clone, PartialEq)]
pub enum WorldOutput {
    /// Show this state and collect one action per seat.
    Step(StepState),
    /// The trial ended: announce `end`; then show `next`, the next trial's first state, or stop
    /// when it is `None` (the session is over).
    TrialOver {
        /// The outcome.
        end: TrialEnd,
        /// Cells each seat visited, start first, one per executed step.
        paths: Vec<Vec<Cell>>,
        /// The next trial's first state.
        next: Option<StepState>,
    },
}

/// Why an action was not taken.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rejection {
    /// It answers another step than the one being played.
    Stale,
    /// The seat has already answered this step.
    Duplicate,
    /// The session is over.
    Finished,
    /// The seat is held by another writer (the first that answered for it, until it misses a
    /// step).
    NotOwner,
}

impl Rejection {
    /// Short description for logs.
    pub fn describe(self, action: &SeatAction, playing: Option<StepKey>) -> String {
        match (self, playing) {
            (Rejection::Stale, Some(p)) => format!("{}: an action for {} while {p} is played", action.seat, action.key),
            (Rejection::Duplicate, _) => format!("{}: a second action for {}", action.seat, action.key),
            (Rejection::NotOwner, _) => {
                format!("{}: an action for {} from a writer that does not hold the seat", action.seat, action.key)
            }
            _ => format!("{}: an action for {} after the session", action.seat, action.key),
        }
    }
}

/// The world of a session: runs `first_run..=last_run` of `exp`, every trial in order.
#[derive(Debug)]
pub struct WorldMachine<'e, D> {
    exp: &'e Experiment,
    last_run: u32,
    draws: D,
    key: StepKey,
    world: World,
    answers: Vec<Option<Move>>,
    /// Who holds each seat: the first origin that answered for it, until it misses a step.
    owners: Vec<Option<Origin>>,
    paths: Vec<Vec<Cell>>,
    finished: bool,
}

impl<'e, D: DrawSource> WorldMachine<'e, D> {
    /// A session of runs `runs.0..=runs.1`, with the world's `draws`; returns the machine and
    /// the first state to show.
    pub fn new(exp: &'e Experiment, runs: (u32, u32), draws: D) -> Result<(Self, StepState), SimError> {
        let starts = starts(exp);
        let mut machine = Self {
            exp,
            last_run: runs.1,
            draws,
            key: StepKey { trial: TrialKey::new(runs.0, 1), step: 1 },
            world: World::new(&exp.maze, &starts),
            answers: vec![None; starts.len()],
            owners: vec![None; starts.len()],
            paths: Vec::new(),
            finished: runs.0 > runs.1,
        };
        if machine.finished {
            return Err(SimError::Draw(format!("no runs in {}..={}", runs.0, runs.1)));
        }
        machine.draws.begin_run(runs.0 as usize)?;
        let first = machine.begin_trial(TrialKey::new(runs.0, 1))?;
        Ok((machine, first))
    }

    /// The step being played, if the session is not over.
    pub fn playing(&self) -> Option<StepKey> {
        (!self.finished).then_some(self.key)
    }

    /// The state of the step being played.
    pub fn state(&self) -> StepState {
        StepState {
            key: self.key,
            cells: self.world.cells().to_vec(),
            observed: self.world.observed().to_vec(),
            last_moves: self.world.last_moves().to_vec(),
        }
    }

    /// Takes `action` from `origin` if it is the first one of its seat for the step being
    /// played and `origin` holds the seat (or it is free: then `origin` takes it).
    pub fn on_action(&mut self, action: &SeatAction, origin: Origin) -> Result<(), Rejection> {
        if self.finished {
            return Err(Rejection::Finished);
        }
        if action.key != self.key {
            return Err(Rejection::Stale);
        }
        let i = self.exp.seats().iter().position(|&s| s == action.seat).ok_or(Rejection::Stale)?;
        if self.owners[i].is_some_and(|o| o != origin) {
            return Err(Rejection::NotOwner);
        }
        match &mut self.answers[i] {
            Some(_) => Err(Rejection::Duplicate),
            slot => {
                *slot = Some(action.r#move);
                self.owners[i] = Some(origin);
                Ok(())
            }
        }
    }

    /// Seats that have not answered the step being played.
    pub fn missing(&self) -> Vec<Seat> {
        self.exp.seats().iter().zip(&self.answers).filter(|(_, a)| a.is_none()).map(|(&s, _)| s).collect()
    }

    /// Every seat has answered: [`WorldMachine::advance`] may be called.
    pub fn all_answered(&self) -> bool {
        !self.finished && self.answers.iter().all(Option::is_some)
    }

    /// Frees every seat for whoever answers for it next: a resumed session's seats are taken
    /// by new nodes (decision 0020).
    pub fn free_seats(&mut self) {
        self.owners.iter_mut().for_each(|o| *o = None);
    }

    /// Moves every seat (the world's draws) and returns the next step, or the trial's end.
    pub fn advance(&mut self) -> Result<WorldOutput, SimError> {
        if !self.all_answered() {
            return Err(SimError::Draw(format!("{}: not every seat has answered", self.key)));
        }
        let moves: Vec<Move> = self.answers.iter().flatten().copied().collect();
        let horizon = self.exp.horizon();
        let t = self.key.step as usize - 1;
        if t + 1 >= horizon {
            return self.end_trial(horizon, None);
        }
        self.world.advance(t, self.exp.seats(), &moves, &mut self.draws)?;
        for (path, &cell) in self.paths.iter_mut().zip(self.world.cells()) {
            path.push(cell);
        }
        if self.world.all_on_goals(&self.exp.maze) {
            return self.end_trial(t + 1, None);
        }
        self.key.step += 1;
        self.answers.iter_mut().for_each(|a| *a = None);
        Ok(WorldOutput::Step(self.state()))
    }

    /// The step's time limit passed: the trial fails, naming the seats that did not answer,
    /// and those seats are free for whoever answers for them next.
    pub fn time_out(&mut self) -> Result<WorldOutput, SimError> {
        let missing = self.missing();
        for (owner, answer) in self.owners.iter_mut().zip(&self.answers) {
            if answer.is_none() {
                *owner = None;
            }
        }
        self.end_trial(self.key.step as usize - 1, Some(FailReason::Timeout(missing)))
    }

    fn end_trial(&mut self, steps: usize, reason: Option<FailReason>) -> Result<WorldOutput, SimError> {
        if self.finished {
            return Err(SimError::Draw("the session is over".into()));
        }
        let result = match (&reason, self.world.joint_goal(&self.exp.maze)) {
            (None, Some(goal)) => TrialResult::Success(goal),
            _ => TrialResult::Fail,
        };
        let key = self.key.trial;
        let end = TrialEnd { key, result, steps, final_cells: self.world.cells().to_vec(), reason };
        let paths = std::mem::take(&mut self.paths);
        let next = match self.next_trial(key) {
            Some(next) => Some(self.begin_trial(next)?),
            None => {
                self.finished = true;
                None
            }
        };
        Ok(WorldOutput::TrialOver { end, paths, next })
    }

    fn next_trial(&self, key: TrialKey) -> Option<TrialKey> {
        if (key.trial as usize) < self.exp.trials {
            Some(TrialKey::new(key.run, key.trial + 1))
        } else {
            (key.run < self.last_run).then(|| TrialKey::new(key.run + 1, 1))
        }
    }

    fn begin_trial(&mut self, key: TrialKey) -> Result<StepState, SimError> {
        if key.run != self.key.trial.run {
            self.draws.begin_run(key.run as usize)?;
        }
        self.draws.begin_trial(key.trial as usize)?;
        let starts = starts(self.exp);
        self.world = World::new(&self.exp.maze, &starts);
        self.paths = starts.iter().map(|&c| vec![c]).collect();
        self.answers = vec![None; starts.len()];
        self.key = StepKey { trial: key, step: 1 };
        Ok(self.state())
    }
}

fn starts(exp: &Experiment) -> Vec<Cell> {
    exp.agents.iter().map(|a| a.start).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dyad::{SeededDraws, Stream};

    fn exp(trials: usize) -> Experiment {
        let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("config/sim2_leader_red.yaml");
        let mut exp = crate::config::load(&path).unwrap().experiment;
        exp.trials = trials;
        exp
    }

    fn act(seat: Seat, key: StepKey, mv: Move) -> SeatAction {
        SeatAction { seat, key, r#move: mv, predicted_other: None }
    }

    #[test]
    fn one_action_per_seat_for_the_step_played_then_a_move_and_a_timeout_fails_the_trial() {
        let exp = exp(2);
        let (mut world, first) = WorldMachine::new(&exp, (1, 1), SeededDraws::new(3, Stream::World)).unwrap();
        assert_eq!((first.key.trial, first.key.step), (TrialKey::new(1, 1), 1));
        assert_eq!(first.cells, starts(&exp));
        assert_eq!(first.last_moves, [None, None]);
        let later = StepKey { step: 2, ..first.key };
        assert_eq!(world.on_action(&act(Seat::White, later, Move::Up), Origin::LOCAL), Err(Rejection::Stale));
        assert_eq!(world.on_action(&act(Seat::White, first.key, Move::Up), Origin::LOCAL), Ok(()));
        assert_eq!(world.on_action(&act(Seat::White, first.key, Move::Down), Origin::LOCAL), Err(Rejection::Duplicate));
        assert_eq!(world.missing(), [Seat::Grey]);
        assert!(!world.all_answered() && world.advance().is_err());
        world.on_action(&act(Seat::Grey, first.key, Move::Wait), Origin::LOCAL).unwrap();
        let WorldOutput::Step(second) = world.advance().unwrap() else { panic!("the trial went on") };
        assert_eq!(second.key, later);
        assert_eq!(second.last_moves, [Some(Move::Up), Some(Move::Wait)]);
        world.on_action(&act(Seat::Grey, later, Move::Wait), Origin::LOCAL).unwrap();
        let WorldOutput::TrialOver { end, paths, next } = world.time_out().unwrap() else { panic!("the trial ended") };
        assert_eq!(
            (end.result, end.steps, end.reason),
            (TrialResult::Fail, 1, Some(FailReason::Timeout(vec![Seat::White])))
        );
        assert_eq!(paths.iter().map(Vec::len).collect::<Vec<_>>(), [2, 2]);
        // White missed the step: its seat is free; grey's stays with its writer.
        let next_key = next.as_ref().unwrap().key;
        let other = Origin([7; 16]);
        assert_eq!(world.on_action(&act(Seat::Grey, next_key, Move::Wait), other), Err(Rejection::NotOwner));
        assert_eq!(world.on_action(&act(Seat::White, next_key, Move::Wait), other), Ok(()));
        let next = next.unwrap();
        assert_eq!((next.key.trial, next.key.step, next.cells.clone()), (TrialKey::new(1, 2), 1, starts(&exp)));
    }

    #[test]
    fn a_trial_lasts_at_most_the_horizon_and_the_session_ends_after_its_last_trial() {
        let exp = exp(1);
        let (mut world, mut state) = WorldMachine::new(&exp, (2, 2), SeededDraws::new(3, Stream::World)).unwrap();
        assert_eq!(state.key.trial, TrialKey::new(2, 1));
        let end = loop {
            for &seat in exp.seats() {
                world.on_action(&act(seat, state.key, Move::Wait), Origin::LOCAL).unwrap();
            }
            match world.advance().unwrap() {
                WorldOutput::Step(s) => state = s,
                WorldOutput::TrialOver { end, next, .. } => {
                    assert!(next.is_none(), "one trial of one run");
                    break end;
                }
            }
        };
        assert_eq!((end.steps, end.result, end.reason), (exp.horizon(), TrialResult::Fail, None));
        assert_eq!(world.playing(), None);
        assert_eq!(world.on_action(&act(Seat::White, state.key, Move::Wait), Origin::LOCAL), Err(Rejection::Finished));
    }
}
