//! A person in a seat (issue 10): what the participant's page shows and which of the page's
//! moves become actions. No I/O and no clock: the driver (`nodes::participant`) pushes the
//! world's checked states and outcomes and the page's commands, publishes the actions it gets
//! back and sends [`SeatView`]s to every open page.
//!
//! A move names the step it answers, and only the step being shown is answered, once: a page
//! reloaded mid-step, or a second tab, sees the same state and cannot move twice or for an old
//! step (decision 0019).

use super::messages::{SeatAction, StepKey, StepState, TrialEnd, TrialKey};
use super::seat_protocol::{SeatInput, SeatProtocol, SeatTurn, WorldSource};
use crate::maze::{Cell, Move, Seat};

/// Where the person is, as the page's `data-phase` names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// The instructions, before anything is played.
    Instructions,
    /// The practice trials' introduction (and the practice trials are played next).
    Practice,
    /// A state is shown and this seat has not answered it.
    YourMove,
    /// This seat answered; the partner or the world has not.
    Waiting,
    /// A trial ended; its result is shown until the next trial's first state.
    TrialOver,
    /// Every trial of the session ended.
    SessionOver,
}

impl Phase {
    /// The `data-phase` value.
    pub const fn name(self) -> &'static str {
        match self {
            Phase::Instructions => "instructions",
            Phase::Practice => "practice",
            Phase::YourMove => "your-move",
            Phase::Waiting => "waiting",
            Phase::TrialOver => "trial-over",
            Phase::SessionOver => "session-over",
        }
    }
}

/// Why a move from the page was not taken.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum MoveRefusal {
    /// Nothing is waiting for a move (instructions, a trial's result, the end).
    #[error("no step is waiting for a move")]
    NotYourTurn,
    /// The move answers another step than the one shown (an old tab, a reload race).
    #[error("the move answers {0}, which is not the step shown")]
    OtherStep(StepKey),
    /// The step shown was answered already (a second tab, a double press).
    #[error("{0} was answered already")]
    Answered(StepKey),
}

/// Everything a page draws; the driver serialises it for every open page.
#[derive(Debug, Clone, PartialEq)]
pub struct SeatView {
    /// The phase.
    pub phase: Phase,
    /// The seat the person plays.
    pub seat: Seat,
    /// The state shown (the last one, during `Waiting` and `TrialOver` too).
    pub state: Option<StepState>,
    /// Every seat's cell at the step before the shown one, within the same trial.
    pub previous: Option<Vec<Cell>>,
    /// The move the person made for the shown state, once made.
    pub answered: Option<Move>,
    /// The last trial's end.
    pub last_end: Option<TrialEnd>,
    /// Whether the trials played now are practice (not the session's record).
    pub practice: bool,
}

/// A person's seat: the seat protocol plus the phase and the one move per shown step.
#[derive(Debug, Clone)]
pub struct ParticipantSeat {
    seat: Seat,
    protocol: SeatProtocol,
    phase: Phase,
    shown: Option<StepState>,
    previous: Option<Vec<Cell>>,
    answered: Option<(StepKey, Move)>,
    last_end: Option<TrialEnd>,
    practice: bool,
    /// Inputs that came while a trial's result is shown, until [`ParticipantSeat::release`].
    held: Vec<(SeatInput, WorldSource)>,
    /// Turns that followed a trial's end in the same input, until the release.
    held_turns: Vec<SeatTurn>,
}

impl ParticipantSeat {
    /// A seat for runs `runs` of `trials` trials, starting at the instructions.
    pub fn new(seat: Seat, runs: (u32, u32), trials: u32, practice: bool) -> Self {
        Self {
            seat,
            protocol: SeatProtocol::new(runs, trials),
            phase: Phase::Instructions,
            shown: None,
            previous: None,
            answered: None,
            last_end: None,
            practice,
            held: Vec::new(),
            held_turns: Vec::new(),
        }
    }

    /// The page was read: to the practice introduction, or straight to the trials. The
    /// world's inputs that came meanwhile are waiting in the protocol's buffer.
    pub fn start(&mut self, with_practice: bool) {
        if self.phase == Phase::Instructions {
            self.phase = if with_practice { Phase::Practice } else { Phase::Waiting };
            self.settle();
        }
    }

    /// Leaves the practice introduction for the trials.
    pub fn begin_trials(&mut self) {
        if self.phase == Phase::Practice {
            self.phase = Phase::Waiting;
            self.settle();
        }
    }

    /// The phase that follows from what was shown and answered (not while reading).
    fn settle(&mut self) {
        if self.reading() {
            return;
        }
        self.phase = if self.last_end.is_some() {
            if self.protocol.is_done() {
                Phase::SessionOver
            } else {
                Phase::TrialOver
            }
        } else if self.shown.is_some() && self.answered.is_none() {
            Phase::YourMove
        } else {
            Phase::Waiting
        };
    }

    /// Whether the person is still reading (instructions or the practice introduction).
    pub fn reading(&self) -> bool {
        matches!(self.phase, Phase::Instructions | Phase::Practice)
    }

    /// A checked state or outcome from the world. While a trial's result is shown, inputs are
    /// held until [`ParticipantSeat::release`], so that the person sees the result before the
    /// next trial begins.
    pub fn on_input(&mut self, input: SeatInput) {
        self.on_input_from(input, WorldSource::LOCAL);
    }

    /// [`ParticipantSeat::on_input`] for an input sent by `from` (the seat follows one world).
    pub fn on_input_from(&mut self, input: SeatInput, from: WorldSource) {
        if self.phase == Phase::TrialOver {
            self.held.push((input, from));
            return;
        }
        let turns = self.protocol.push_from(input, from);
        self.play(turns);
    }

    /// Inputs refused because another participant than the followed world sent them.
    pub fn foreign(&self) -> usize {
        self.protocol.foreign
    }

    /// The result was shown long enough: the held inputs go on.
    pub fn release(&mut self) {
        if self.phase != Phase::TrialOver {
            return;
        }
        self.last_end = None;
        self.shown = None;
        self.previous = None;
        self.phase = Phase::Waiting;
        let turns = std::mem::take(&mut self.held_turns);
        self.play(turns);
        for (input, from) in std::mem::take(&mut self.held) {
            self.on_input_from(input, from);
        }
    }

    /// Plays turns in order; after a trial's end (while not reading) the rest wait for
    /// [`ParticipantSeat::release`].
    fn play(&mut self, turns: Vec<SeatTurn>) {
        let mut turns = turns.into_iter();
        while let Some(turn) = turns.next() {
            match turn {
                SeatTurn::Begin(_) => self.last_end = None,
                SeatTurn::Answer(state) => {
                    let same_trial = self.shown.as_ref().filter(|s| s.key.trial == state.key.trial);
                    self.previous = same_trial.map(|s| s.cells.clone());
                    self.shown = Some(state);
                    self.answered = None;
                }
                SeatTurn::End(end) => {
                    self.last_end = Some(end);
                    if !self.reading() {
                        self.held_turns.extend(turns);
                        break;
                    }
                }
            }
        }
        self.settle();
    }

    /// A move from the page for step `key`: the action to publish, or why not.
    pub fn on_move(&mut self, key: StepKey, r#move: Move) -> Result<SeatAction, MoveRefusal> {
        let Some(shown) = self.shown.as_ref().filter(|_| matches!(self.phase, Phase::YourMove | Phase::Waiting)) else {
            return Err(MoveRefusal::NotYourTurn);
        };
        if shown.key != key {
            return Err(MoveRefusal::OtherStep(key));
        }
        if self.answered.is_some() {
            return Err(MoveRefusal::Answered(key));
        }
        self.answered = Some((key, r#move));
        self.settle();
        Ok(SeatAction { seat: self.seat, key, r#move, predicted_other: None })
    }

    /// A resumed session (decision 0020): the trials up to `last` ended before; the next one
    /// is played.
    pub fn resume_after(&mut self, last: TrialKey) {
        self.protocol.resume_after(last);
    }

    /// Every trial of the session ended.
    pub fn is_done(&self) -> bool {
        self.protocol.is_done()
    }

    /// The step shown and not answered yet, if any.
    pub fn waiting_for(&self) -> Option<StepKey> {
        (self.phase == Phase::YourMove).then(|| self.shown.as_ref().map(|s| s.key)).flatten()
    }

    /// What the page shows now.
    pub fn view(&self) -> SeatView {
        SeatView {
            phase: self.phase,
            seat: self.seat,
            state: self.shown.clone(),
            previous: self.previous.clone(),
            answered: self.answered.map(|(_, m)| m),
            last_end: self.last_end.clone(),
            practice: self.practice,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::maze::Maze;

    fn state(trial: u32, step: u32) -> StepState {
        let maze = Maze::paper();
        let cell = |n| maze.grid.cell(n).unwrap();
        StepState {
            key: StepKey { trial: TrialKey::new(1, trial), step },
            cells: vec![cell(19), cell(3)],
            observed: vec![cell(19), cell(3)],
            last_moves: vec![None, None],
        }
    }

    #[test]
    fn a_shown_step_takes_one_move_and_no_other_step_takes_any() {
        let mut seat = ParticipantSeat::new(Seat::White, (1, 1), 2, false);
        seat.on_input(SeatInput::State(state(1, 1)));
        assert_eq!(seat.view().phase, Phase::Instructions, "reading comes first; the state waits");
        assert_eq!(seat.on_move(state(1, 1).key, Move::Up), Err(MoveRefusal::NotYourTurn));
        seat.start(false);
        seat.on_input(SeatInput::State(state(1, 1)));
        assert_eq!(seat.view().phase, Phase::YourMove);
        assert_eq!(seat.on_move(state(1, 2).key, Move::Up), Err(MoveRefusal::OtherStep(state(1, 2).key)));
        let action = seat.on_move(state(1, 1).key, Move::Left).unwrap();
        assert_eq!((action.seat, action.r#move), (Seat::White, Move::Left));
        assert_eq!(seat.view().phase, Phase::Waiting);
        // A second tab, or the same page reloaded, pressing again.
        assert_eq!(seat.on_move(state(1, 1).key, Move::Right), Err(MoveRefusal::Answered(state(1, 1).key)));
        seat.on_input(SeatInput::State(state(1, 2)));
        assert_eq!(seat.waiting_for(), Some(state(1, 2).key));
    }

    #[test]
    fn a_result_is_shown_until_released_even_when_the_next_trial_came_first() {
        let mut seat = ParticipantSeat::new(Seat::White, (1, 1), 3, false);
        seat.start(false);
        seat.on_input(SeatInput::State(state(1, 1)));
        seat.on_move(state(1, 1).key, Move::Up).unwrap();
        // Trial 2's first state overtakes trial 1's outcome (other topic): it waits in the
        // protocol, then in the seat until the result has been shown.
        seat.on_input(SeatInput::State(state(2, 1)));
        let end = TrialEnd {
            key: TrialKey::new(1, 1),
            result: crate::dyad::TrialResult::Fail,
            steps: 1,
            final_cells: state(1, 1).cells,
            reason: None,
        };
        seat.on_input(SeatInput::End(end));
        assert_eq!(seat.view().phase, Phase::TrialOver);
        assert!(seat.view().last_end.is_some());
        seat.release();
        assert_eq!(seat.view().phase, Phase::YourMove);
        assert_eq!(seat.waiting_for(), Some(state(2, 1).key));
    }
}
