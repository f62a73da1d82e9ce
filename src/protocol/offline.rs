//! The offline driver: one run of the lock-step in one process, the world machine and one
//! agent seat per seat passing checked values to each other (what the nodes pass over DDS).
//! `simulate`, the batch and the golden-trace replay all run through here.

use super::agent_seat::{AgentReply, AgentSeat};
use super::messages::{Origin, SeatAction, StepState, TrialEnd};
use super::seat_protocol::SeatInput;
use super::world_machine::{WorldMachine, WorldOutput};
use crate::dyad::{DrawSource, Experiment, Stream, TrialPlay, TrialRecord};
use crate::error::SimError;

/// What the offline driver passes between the machines, for a caller that watches a run
/// (a fit's record of a simulated seat, `fit::simulated_record`).
#[derive(Debug, Clone, Copy)]
pub enum Passed<'a> {
    /// A state the world showed every seat.
    State(&'a StepState),
    /// An action a seat answered with.
    Action(&'a SeatAction),
    /// A trial's end, handed to every seat.
    End(&'a TrialEnd),
}

/// Plays run `run` of `exp`: every trial, with each stream's draws from `draws(stream)`.
pub fn run_trials<D: DrawSource>(
    exp: &Experiment,
    run: usize,
    draws: impl FnMut(Stream) -> D,
) -> Result<Vec<TrialRecord>, SimError> {
    run_trials_watched(exp, run, draws, |_| {})
}

/// [`run_trials`], showing `watch` everything passed, in order.
pub fn run_trials_watched<D: DrawSource>(
    exp: &Experiment,
    run: usize,
    mut draws: impl FnMut(Stream) -> D,
    mut watch: impl FnMut(Passed<'_>),
) -> Result<Vec<TrialRecord>, SimError> {
    let run = u32::try_from(run).map_err(|_| SimError::Draw(format!("run {run} is out of range")))?;
    let (mut world, first) = WorldMachine::new(exp, (run, run), draws(Stream::World))?;
    let mut seats: Vec<AgentSeat<'_, D>> =
        exp.seats().iter().map(|&s| AgentSeat::new(exp, s, (run, run), draws(Stream::Seat(s)))).collect();
    let mut records = Vec::with_capacity(exp.trials);
    let mut state = first;
    loop {
        watch(Passed::State(&state));
        for seat in seats.iter_mut() {
            for reply in seat.on_input(SeatInput::State(state.clone()))? {
                if let AgentReply::Act { action, .. } = reply {
                    watch(Passed::Action(&action));
                    world
                        .on_action(&action, Origin::LOCAL)
                        .map_err(|r| SimError::Draw(r.describe(&action, world.playing())))?;
                }
            }
        }
        match world.advance()? {
            WorldOutput::Step(next) => state = next,
            WorldOutput::TrialOver { end, next, .. } => {
                watch(Passed::End(&end));
                records.push(trial_record(&mut seats, &end)?);
                match next {
                    Some(next) => state = next,
                    None => return Ok(records),
                }
            }
        }
    }
}

/// Hands the trial's end to every seat and assembles what they recorded.
fn trial_record<D: DrawSource>(seats: &mut [AgentSeat<'_, D>], end: &TrialEnd) -> Result<TrialRecord, SimError> {
    let mut agents = Vec::with_capacity(seats.len());
    let mut steps = Vec::with_capacity(seats.len());
    let mut rebuild = false;
    for seat in seats.iter_mut() {
        for reply in seat.on_input(SeatInput::End(end.clone()))? {
            if let AgentReply::TrialDone { record, steps: s, rebuilt, .. } = reply {
                agents.push(*record);
                steps.push(s);
                rebuild = rebuilt;
            }
        }
    }
    if agents.len() != seats.len() {
        return Err(SimError::Draw(format!(
            "{}: {} of {} seats recorded the trial",
            end.key,
            agents.len(),
            seats.len()
        )));
    }
    let play = TrialPlay { steps, t_end: end.steps, final_positions: end.final_cells.clone(), outcome: end.result };
    Ok(TrialRecord { trial: end.key.trial as usize, rebuild, agents, play })
}
