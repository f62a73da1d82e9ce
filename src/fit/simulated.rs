//! A seat's record of a simulated session: one run of an experiment played offline exactly
//! as `simulate` plays it (the world machine and one agent seat per seat, the seeded streams
//! of decision 0002), with what one seat received and did kept. Recovery studies and the
//! benchmarks fit these; a bag of the same run gives the same record (`tests/fit.rs`).

use super::record::{RecordedTrial, SeatRecord};
use crate::dyad::{Experiment, SeededDraws, Stream};
use crate::error::SimError;
use crate::maze::Seat;
use crate::protocol::{AgentReply, AgentSeat, Origin, SeatInput, WorldMachine, WorldOutput};
use std::collections::BTreeMap;

/// Run `run` of `exp` (seed `exp.seed`), and `seat`'s record of it.
pub fn simulated_record(exp: &Experiment, run: u32, seat: Seat) -> Result<SeatRecord, SimError> {
    let seeded = |owner: Stream| SeededDraws::new(exp.seed, owner);
    let (mut world, mut state) = WorldMachine::new(exp, (run, run), seeded(Stream::World))?;
    let mut seats: Vec<AgentSeat<'_, SeededDraws>> =
        exp.seats().iter().map(|&s| AgentSeat::new(exp, s, (run, run), seeded(Stream::Seat(s)))).collect();
    let (mut trials, mut states, mut moves) = (Vec::new(), Vec::new(), BTreeMap::new());
    loop {
        states.push(state.clone());
        for agent in seats.iter_mut() {
            for reply in agent.on_input(SeatInput::State(state.clone()))? {
                if let AgentReply::Act { action, .. } = reply {
                    world
                        .on_action(&action, Origin::LOCAL)
                        .map_err(|r| SimError::Draw(r.describe(&action, world.playing())))?;
                    if action.seat == seat {
                        moves.insert(action.key.step, action.r#move);
                    }
                }
            }
        }
        let next = match world.advance()? {
            WorldOutput::Step(next) => Some(next),
            WorldOutput::TrialOver { end, next, .. } => {
                for agent in seats.iter_mut() {
                    agent.on_input(SeatInput::End(end.clone()))?;
                }
                let (states, moves) = (std::mem::take(&mut states), std::mem::take(&mut moves));
                trials.push(RecordedTrial { key: end.key, states, end, moves });
                next
            }
        };
        match next {
            Some(next) => state = next,
            None => return Ok(SeatRecord::new(seat, trials)),
        }
    }
}
