//! The seat side of the lock-step, shared by every kind of seat (the active-inference agent,
//! a replayed participant, a person): which world states to answer, in which order, and when
//! a trial begins and ends. No I/O: a driver pushes the states and outcomes it receives (already
//! checked at the wire boundary) and acts on the turns it gets back.
//!
//! States and outcomes travel on different topics, so a seat may receive the next trial's
//! first state before the current trial's outcome: inputs for later trials wait in a bounded
//! buffer until their turn. Trials follow each other in the world's order: once a seat has
//! played or seen the end of a trial, only the next one can begin. A seat that has seen
//! nothing yet begins with the session's first trial, or, when it joined late or came back
//! after a crash, with the trial after the first end it sees.
//!
//! Anyone on the domain can write the world's topics. A seat follows one world: the sender of
//! the first input that moved it (its first trial's start, or the first end a late seat
//! sees). Inputs from any other sender are refused and counted, also those that were waiting
//! for their turn, so a well-formed state forged for the very trial that comes next is not
//! taken once the seat has heard its world (decision 0024).

use super::messages::{StepState, TrialEnd, TrialKey};
use std::collections::VecDeque;

/// Who sent a seat's input: the DDS participant (its GUID prefix), or [`WorldSource::LOCAL`]
/// for drivers that hold the world themselves (offline runs, practice, fast-forward).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct WorldSource(pub [u8; 12]);

impl WorldSource {
    /// The world in the same process. It pins nothing, so a seat fast-forwarded locally
    /// (decision 0020) still follows the remote world it hears first.
    pub const LOCAL: WorldSource = WorldSource([0; 12]);
}

impl std::fmt::Display for WorldSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.0.iter().try_for_each(|b| write!(f, "{b:02x}"))
    }
}

/// A checked message for a seat.
#[derive(Debug, Clone, PartialEq)]
pub enum SeatInput {
    /// A world state.
    State(StepState),
    /// A trial's outcome.
    End(TrialEnd),
}

impl SeatInput {
    fn trial(&self) -> TrialKey {
        match self {
            SeatInput::State(s) => s.key.trial,
            SeatInput::End(e) => e.key,
        }
    }
}

/// What a seat is to do, in order.
#[derive(Debug, Clone, PartialEq)]
pub enum SeatTurn {
    /// A trial begins (its first state follows as [`SeatTurn::Answer`]).
    Begin(TrialKey),
    /// Answer this state: the next step of the current trial.
    Answer(StepState),
    /// The current trial ended.
    End(TrialEnd),
}

/// Most inputs for later trials kept while the current one is played; beyond it the oldest
/// go (a peer flooding future states cannot exhaust memory).
pub const MAX_PENDING: usize = 1024;

/// Where a seat is in the session.
#[derive(Debug, Clone)]
pub struct SeatProtocol {
    first_run: u32,
    last_run: u32,
    trials: u32,
    /// The last trial that ended (played or not).
    last_ended: Option<TrialKey>,
    /// The trial being played and the last step answered.
    current: Option<(TrialKey, u32)>,
    pending: VecDeque<(SeatInput, WorldSource)>,
    /// The world this seat follows, once an input from it moved the seat.
    world: Option<WorldSource>,
    /// Inputs dropped as stale, duplicate or out of order.
    pub ignored: usize,
    /// Inputs refused because another sender than the followed world sent them.
    pub foreign: usize,
}

/// What an input means for the seat where it is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Class {
    /// The next step of the current trial.
    Answer,
    /// The current trial's end.
    EndCurrent,
    /// The first step of the trial that comes next.
    Begin,
    /// The end of the trial that comes next, which this seat did not play.
    EndUnplayed,
    /// For a later trial: kept until its turn.
    Later,
    /// Old, duplicate, or a step of a trial whose start the seat missed.
    Stale,
}

impl SeatProtocol {
    /// A seat of a session of runs `runs.0..=runs.1`, `trials` trials each.
    pub fn new(runs: (u32, u32), trials: u32) -> Self {
        Self {
            first_run: runs.0,
            last_run: runs.1,
            trials,
            last_ended: None,
            current: None,
            pending: VecDeque::new(),
            world: None,
            ignored: 0,
            foreign: 0,
        }
    }

    /// A resumed session (decision 0020): the trials up to `last` ended before this seat came.
    pub fn resume_after(&mut self, last: TrialKey) {
        self.last_ended = Some(last);
        self.current = None;
    }

    /// The trial being played.
    pub fn current(&self) -> Option<TrialKey> {
        self.current.map(|(k, _)| k)
    }

    /// The session's last trial has ended.
    pub fn is_done(&self) -> bool {
        self.last_ended == Some(TrialKey::new(self.last_run, self.trials))
    }

    /// The world this seat follows, once one moved it.
    pub fn world(&self) -> Option<WorldSource> {
        self.world
    }

    /// Takes one input from the world in the same process (see [`SeatProtocol::push_from`]).
    pub fn push(&mut self, input: SeatInput) -> Vec<SeatTurn> {
        self.push_from(input, WorldSource::LOCAL)
    }

    /// Takes one input sent by `from` and returns the turns it (and any input it unblocks)
    /// gives.
    pub fn push_from(&mut self, input: SeatInput, from: WorldSource) -> Vec<SeatTurn> {
        if self.is_foreign(from) {
            self.foreign += 1;
            return Vec::new();
        }
        match self.classify(&input) {
            Class::Later => {
                if self.pending.len() >= MAX_PENDING {
                    self.pending.pop_front();
                    self.ignored += 1;
                }
                self.pending.push_back((input, from));
                Vec::new()
            }
            Class::Stale => {
                self.ignored += 1;
                Vec::new()
            }
            class => {
                // What a driver replays itself (a resumed seat's fast-forward) pins nothing:
                // the seat then follows the first remote world it hears.
                if from != WorldSource::LOCAL {
                    self.world = Some(from);
                }
                let mut turns = self.apply(class, input);
                // What was waiting may be next now; repeat until nothing moves.
                while let Some(i) =
                    self.pending.iter().position(|(p, f)| self.is_foreign(*f) || self.classify(p) != Class::Later)
                {
                    let Some((p, f)) = self.pending.remove(i) else { break };
                    if self.is_foreign(f) {
                        self.foreign += 1;
                        continue;
                    }
                    match self.classify(&p) {
                        Class::Stale => self.ignored += 1,
                        class => turns.extend(self.apply(class, p)),
                    }
                }
                turns
            }
        }
    }

    fn is_foreign(&self, from: WorldSource) -> bool {
        self.world.is_some_and(|w| w != from)
    }

    /// The trial that may begin next: the one after the last that ended, or the session's first
    /// for a seat that has seen no end yet. A seat that joins later (or comes back) begins
    /// after the first end it sees, so a start that does not come from the world (a forged or
    /// replayed state for a later trial) cannot seat it early.
    fn next(&self) -> TrialKey {
        self.last_ended.map_or(TrialKey::new(self.first_run, 1), |last| self.next_after(last))
    }

    /// The trial that comes after `key` in the world's order.
    fn next_after(&self, key: TrialKey) -> TrialKey {
        if key.trial < self.trials {
            TrialKey::new(key.run, key.trial + 1)
        } else {
            TrialKey::new(key.run + 1, 1)
        }
    }

    fn classify(&self, input: &SeatInput) -> Class {
        let key = input.trial();
        if self.last_ended.is_some_and(|last| key <= last) {
            return Class::Stale;
        }
        match (self.current, input) {
            (Some((playing, answered)), SeatInput::State(s)) if key == playing => {
                if s.key.step == answered + 1 {
                    Class::Answer
                } else {
                    Class::Stale
                }
            }
            (Some((playing, _)), SeatInput::End(_)) if key == playing => Class::EndCurrent,
            (Some((playing, _)), _) if key < playing => Class::Stale,
            (Some(_), _) => Class::Later,
            // The end of any trial tells a seat that saw none where the session is.
            (None, SeatInput::End(_)) if self.last_ended.is_none() => Class::EndUnplayed,
            (None, _) if key != self.next() => Class::Later,
            (None, SeatInput::State(s)) if s.key.step == 1 => Class::Begin,
            (None, SeatInput::State(_)) => Class::Stale,
            (None, SeatInput::End(_)) => Class::EndUnplayed,
        }
    }

    fn apply(&mut self, class: Class, input: SeatInput) -> Vec<SeatTurn> {
        let key = input.trial();
        match (class, input) {
            (Class::Answer, SeatInput::State(s)) => {
                self.current = Some((key, s.key.step));
                vec![SeatTurn::Answer(s)]
            }
            (Class::Begin, SeatInput::State(s)) => {
                self.current = Some((key, 1));
                vec![SeatTurn::Begin(key), SeatTurn::Answer(s)]
            }
            (Class::EndCurrent, SeatInput::End(e)) => {
                self.current = None;
                self.last_ended = Some(key);
                vec![SeatTurn::End(e)]
            }
            (Class::EndUnplayed, SeatInput::End(_)) => {
                self.last_ended = Some(key);
                Vec::new()
            }
            _ => Vec::new(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dyad::TrialResult;
    use crate::maze::Cell;
    use crate::protocol::messages::StepKey;

    fn state(run: u32, trial: u32, step: u32) -> SeatInput {
        SeatInput::State(StepState {
            key: StepKey { trial: TrialKey::new(run, trial), step },
            cells: vec![Cell::from_index(0); 2],
            observed: vec![Cell::from_index(0); 2],
            last_moves: vec![None; 2],
        })
    }

    fn end(run: u32, trial: u32) -> SeatInput {
        SeatInput::End(TrialEnd {
            key: TrialKey::new(run, trial),
            result: TrialResult::Fail,
            steps: 1,
            final_cells: vec![Cell::from_index(0); 2],
            reason: None,
        })
    }

    fn kinds(turns: &[SeatTurn]) -> Vec<String> {
        turns
            .iter()
            .map(|t| match t {
                SeatTurn::Begin(k) => format!("begin {}/{}", k.run, k.trial),
                SeatTurn::Answer(s) => format!("answer {}/{}/{}", s.key.trial.run, s.key.trial.trial, s.key.step),
                SeatTurn::End(e) => format!("end {}/{}", e.key.run, e.key.trial),
            })
            .collect()
    }

    #[test]
    fn steps_are_answered_once_in_order_and_trials_follow_each_other() {
        let mut p = SeatProtocol::new((1, 2), 2);
        assert_eq!(kinds(&p.push(state(1, 1, 1))), ["begin 1/1", "answer 1/1/1"]);
        assert!(p.push(state(1, 1, 1)).is_empty(), "a duplicate");
        assert_eq!(kinds(&p.push(state(1, 1, 2))), ["answer 1/1/2"]);
        // The next trial's start overtakes the outcome: it waits for it.
        assert!(p.push(state(1, 2, 1)).is_empty());
        assert_eq!(kinds(&p.push(end(1, 1))), ["end 1/1", "begin 1/2", "answer 1/2/1"]);
        assert_eq!(kinds(&p.push(end(1, 2))), ["end 1/2"]);
        assert_eq!(kinds(&p.push(state(2, 1, 1))), ["begin 2/1", "answer 2/1/1"]);
        assert!(!p.is_done());
        p.push(end(2, 1));
        p.push(state(2, 2, 1));
        p.push(end(2, 2));
        assert!(p.is_done());
        assert!(p.push(state(1, 2, 1)).is_empty(), "a trial already played");
        assert_eq!(p.ignored, 2);
    }

    #[test]
    fn a_state_for_a_later_trial_does_not_skip_the_next_one() {
        // A peer sends a (well-formed) start of trial 3 during trial 1: trial 2 still comes
        // next, and trial 3 begins only after trial 2 ends.
        let mut p = SeatProtocol::new((1, 1), 3);
        p.push(state(1, 1, 1));
        assert!(p.push(state(1, 3, 1)).is_empty());
        assert_eq!(kinds(&p.push(end(1, 1))), ["end 1/1"]);
        assert_eq!(kinds(&p.push(state(1, 2, 1))), ["begin 1/2", "answer 1/2/1"]);
        assert_eq!(kinds(&p.push(end(1, 2))), ["end 1/2", "begin 1/3", "answer 1/3/1"]);
    }

    #[test]
    fn a_late_seat_begins_after_the_first_end_it_sees_and_skips_trials_it_missed() {
        let mut p = SeatProtocol::new((1, 1), 5);
        assert!(p.push(state(1, 2, 3)).is_empty(), "mid-trial: wait");
        assert!(p.push(end(1, 2)).is_empty());
        assert!(p.push(end(1, 4)).is_empty(), "not next: waits");
        assert_eq!(kinds(&p.push(state(1, 3, 1))), ["begin 1/3", "answer 1/3/1"]);
        assert_eq!(kinds(&p.push(end(1, 3))), ["end 1/3"]);
        // Trial 4 ended without this seat (its end was waiting); trial 5 may begin.
        assert_eq!(kinds(&p.push(state(1, 5, 1))), ["begin 1/5", "answer 1/5/1"]);
        assert_eq!(p.ignored, 1, "the state of trial 2 once trial 2 had ended");
    }

    #[test]
    fn a_new_seat_is_not_seated_early_by_a_later_trials_start() {
        // The start of trial 3 (forged, or replayed from a recording) reaches a seat that has
        // seen nothing before the world's first state: it waits, and trial 1 is played.
        let mut p = SeatProtocol::new((1, 1), 3);
        assert!(p.push(state(1, 3, 1)).is_empty());
        assert_eq!(kinds(&p.push(state(1, 1, 1))), ["begin 1/1", "answer 1/1/1"]);
        // A seat that comes back between a trial's start and its end waits for the end.
        let mut back = SeatProtocol::new((1, 1), 3);
        assert!(back.push(state(1, 2, 1)).is_empty());
        assert!(back.push(end(1, 2)).is_empty());
        assert_eq!(kinds(&back.push(state(1, 3, 1))), ["begin 1/3", "answer 1/3/1"]);
    }

    #[test]
    fn a_seat_follows_the_world_that_moved_it_and_refuses_every_other_sender() {
        let (world, forger) = (WorldSource([1; 12]), WorldSource([2; 12]));
        let mut p = SeatProtocol::new((1, 1), 3);
        // Before the world's first state: the forger's start of trial 2 waits, its start of
        // trial 1 would be taken (a seat that heard nobody cannot tell), so it sends none.
        assert!(p.push_from(state(1, 2, 1), forger).is_empty());
        assert_eq!(p.world(), None);
        assert_eq!(kinds(&p.push_from(state(1, 1, 1), world)), ["begin 1/1", "answer 1/1/1"]);
        assert_eq!(p.world(), Some(world));
        // The forger's next step and end of the current trial are refused.
        assert!(p.push_from(state(1, 1, 2), forger).is_empty());
        assert!(p.push_from(end(1, 1), forger).is_empty());
        assert_eq!(kinds(&p.push_from(state(1, 1, 2), world)), ["answer 1/1/2"]);
        // The forged start of trial 2 that was waiting went when the world was heard, so trial
        // 2 begins with the world's own start.
        assert_eq!(kinds(&p.push_from(end(1, 1), world)), ["end 1/1"]);
        assert_eq!(p.foreign, 3);
        assert_eq!(kinds(&p.push_from(state(1, 2, 1), world)), ["begin 1/2", "answer 1/2/1"]);
    }

    #[test]
    fn a_seat_fast_forwarded_locally_follows_the_first_remote_world() {
        let (world, forger) = (WorldSource([1; 12]), WorldSource([2; 12]));
        let mut p = SeatProtocol::new((1, 1), 3);
        p.push(state(1, 1, 1));
        assert_eq!(kinds(&p.push(end(1, 1))), ["end 1/1"]);
        assert_eq!(p.world(), None);
        assert_eq!(kinds(&p.push_from(state(1, 2, 1), world)), ["begin 1/2", "answer 1/2/1"]);
        assert!(p.push_from(state(1, 2, 2), forger).is_empty());
        assert_eq!(p.world(), Some(world));
    }

    #[test]
    fn a_late_seat_follows_the_sender_of_the_first_end_it_sees() {
        let (world, forger) = (WorldSource([1; 12]), WorldSource([2; 12]));
        let mut p = SeatProtocol::new((1, 1), 5);
        assert!(p.push_from(end(1, 2), world).is_empty());
        assert_eq!(p.world(), Some(world));
        assert!(p.push_from(state(1, 3, 1), forger).is_empty());
        assert_eq!(kinds(&p.push_from(state(1, 3, 1), world)), ["begin 1/3", "answer 1/3/1"]);
        assert_eq!(p.foreign, 1);
    }

    #[test]
    fn the_buffer_is_bounded() {
        let mut p = SeatProtocol::new((1, 1), 2);
        p.push(state(1, 1, 1));
        for _ in 0..MAX_PENDING + 10 {
            p.push(state(1, 2, 1));
        }
        assert_eq!(p.pending.len(), MAX_PENDING);
        assert_eq!(p.ignored, 10);
    }
}
