//! Practice trials for a person (issue 10): the person's seat against the model partner, with
//! the world machine, all in one process and off the record. Nothing goes over DDS, so the
//! recorded session's world, draws and trials are untouched (decision 0019). The driver feeds
//! the page's moves and releases each result after showing it, as in the recorded trials.

use super::agent_seat::{AgentReply, AgentSeat};
use super::messages::{Origin, StepKey, StepState};
use super::participant::{MoveRefusal, ParticipantSeat, SeatView};
use super::seat_protocol::SeatInput;
use super::world_machine::{WorldMachine, WorldOutput};
use crate::dyad::{Experiment, SeededDraws, Stream};
use crate::error::SimError;
use crate::maze::{Move, Seat};

/// The practice experiment of `exp`: its set-up, `trials` trials of one run, and a seed of its
/// own (`seed + PRACTICE_SEED_OFFSET`), so practice draws never coincide with a recorded run's.
pub fn practice_experiment(exp: &Experiment, trials: u32) -> Experiment {
    let mut practice = exp.clone();
    practice.runs = 1;
    practice.trials = trials as usize;
    practice.seed = exp.seed.wrapping_add(PRACTICE_SEED_OFFSET);
    practice.changes_of_mind.clear();
    practice
}

/// Added to the experiment's seed for practice (documented in decision 0019).
pub const PRACTICE_SEED_OFFSET: u64 = 1_000_003;

/// A practice session in progress.
pub struct PracticeSession<'e> {
    world: WorldMachine<'e, SeededDraws>,
    partner: AgentSeat<'e, SeededDraws>,
    person: ParticipantSeat,
}

impl<'e> PracticeSession<'e> {
    /// Starts `exp` (a [`practice_experiment`]) with the person in `seat`: the first state is
    /// shown and the partner has answered it.
    pub fn new(exp: &'e Experiment, seat: Seat) -> Result<Self, SimError> {
        let (world, first) = WorldMachine::new(exp, (1, 1), SeededDraws::new(exp.seed, Stream::World))?;
        let other =
            *exp.seats().iter().find(|&&s| s != seat).ok_or_else(|| SimError::Draw("no partner seat".into()))?;
        let partner = AgentSeat::new(exp, other, (1, 1), SeededDraws::new(exp.seed, Stream::Seat(other)));
        let mut person = ParticipantSeat::new(seat, (1, 1), exp.trials as u32, true);
        person.start(false);
        let mut session = Self { world, partner, person };
        session.show(first)?;
        Ok(session)
    }

    fn show(&mut self, state: StepState) -> Result<(), SimError> {
        for reply in self.partner.on_input(SeatInput::State(state.clone()))? {
            if let AgentReply::Act { action, .. } = reply {
                self.world.on_action(&action, Origin::LOCAL).map_err(|r| SimError::Draw(format!("{r:?}")))?;
            }
        }
        self.person.on_input(SeatInput::State(state));
        Ok(())
    }

    /// The person's move for step `key`; `Ok(false)` when the page sent a move that does not
    /// answer the shown step (refused, nothing changes).
    pub fn on_move(&mut self, key: StepKey, r#move: Move) -> Result<Result<(), MoveRefusal>, SimError> {
        let action = match self.person.on_move(key, r#move) {
            Ok(action) => action,
            Err(refusal) => return Ok(Err(refusal)),
        };
        self.world.on_action(&action, Origin::LOCAL).map_err(|r| SimError::Draw(format!("{r:?}")))?;
        match self.world.advance()? {
            WorldOutput::Step(next) => self.show(next)?,
            WorldOutput::TrialOver { end, next, .. } => {
                self.partner.on_input(SeatInput::End(end.clone()))?;
                self.person.on_input(SeatInput::End(end));
                if let Some(next) = next {
                    self.show(next)?;
                }
            }
        }
        Ok(Ok(()))
    }

    /// The result was shown long enough: the next trial begins.
    pub fn release(&mut self) {
        self.person.release();
    }

    /// What the page shows.
    pub fn view(&self) -> SeatView {
        self.person.view()
    }

    /// Every practice trial ended.
    pub fn is_done(&self) -> bool {
        self.person.is_done()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::protocol::Phase;

    #[test]
    fn a_person_plays_practice_trials_to_the_end_against_the_model() {
        let cfg = crate::config::load(std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/config/sim2_leader_red.yaml"
        )))
        .unwrap();
        let practice = practice_experiment(&cfg.experiment, 2);
        let mut session = PracticeSession::new(&practice, Seat::White).unwrap();
        let mut moves = 0;
        while !session.is_done() {
            let view = session.view();
            match view.phase {
                Phase::YourMove => {
                    let key = view.state.unwrap().key;
                    assert_eq!(session.on_move(key, Move::Wait).unwrap(), Ok(()));
                    // The same step again (a second tab): refused, nothing changes.
                    assert!(session.on_move(key, Move::Up).unwrap().is_err());
                    moves += 1;
                }
                Phase::TrialOver => session.release(),
                other => panic!("unexpected phase {other:?}"),
            }
            assert!(moves < 100, "practice did not end");
        }
        assert_eq!(session.view().phase, Phase::SessionOver);
        assert_eq!(moves, 2 * practice.horizon(), "waiting every step plays both trials to the horizon");
    }
}
