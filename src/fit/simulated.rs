//! A seat's record of a simulated session: one run of an experiment played offline exactly
//! as `simulate` plays it (the world machine and one agent seat per seat, the seeded streams
//! of decision 0002, through the same driver, `protocol::run_trials_watched`), with what one
//! seat received and did kept. Recovery studies and the
//! benchmarks fit these; a bag of the same run gives the same record (`tests/fit.rs`).

use super::record::{RecordedTrial, SeatRecord};
use crate::dyad::{Experiment, SeededDraws};
use crate::error::SimError;
use crate::maze::Seat;
use crate::protocol::{run_trials_watched, Passed, StepState};
use std::collections::BTreeMap;

/// Run `run` of `exp` (seed `exp.seed`), and `seat`'s record of it.
pub fn simulated_record(exp: &Experiment, run: u32, seat: Seat) -> Result<SeatRecord, SimError> {
    let (mut trials, mut states, mut moves): (Vec<RecordedTrial>, Vec<StepState>, BTreeMap<_, _>) =
        (Vec::new(), Vec::new(), BTreeMap::new());
    let draws = |owner| SeededDraws::new(exp.seed, owner);
    run_trials_watched(exp, run as usize, draws, |passed| match passed {
        Passed::State(s) => states.push(s.clone()),
        Passed::Action(a) if a.seat == seat => {
            moves.insert(a.key.step, a.r#move);
        }
        Passed::Action(_) => {}
        Passed::End(end) => {
            let (states, moves) = (std::mem::take(&mut states), std::mem::take(&mut moves));
            trials.push(RecordedTrial { key: end.key, states, end: end.clone(), moves });
        }
    })?;
    Ok(SeatRecord::new(seat, trials))
}
