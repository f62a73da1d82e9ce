//! `simulate --bag`: the messages a distributed run would carry, on the same topics, written
//! straight into a bag on a simulated clock (10 ms per step), without DDS.

use super::{BagError, BagWriter};
use crate::config::ExperimentConfig;
use crate::dyad::{Experiment, TrialRecord};
use crate::interface::std_types::{agent_pose, maze_markers};
use crate::interface::topics::Topic;
use crate::interface::{boundary, from_core, Time};

/// A simulated clock: 1 s after the epoch at the start, 10 ms per step, 1 µs between messages.
#[derive(Debug, Clone, Copy)]
pub struct SimClock {
    now: u64,
}

impl Default for SimClock {
    fn default() -> Self {
        Self { now: 1_000_000_000 }
    }
}

impl SimClock {
    fn tick(&mut self, ns: u64) -> (u64, Time) {
        self.now += ns;
        (self.now, Time::from_nanos(self.now))
    }
}

/// Writes the latched layout, markers and parameters, then every trial of every run in order,
/// as the world and agent nodes publish them. `ids[seat]` maps the seat's plan indices to plan
/// numbers.
pub fn write_runs(
    bag: &mut BagWriter,
    cfg: &ExperimentConfig,
    runs: &[(usize, Vec<TrialRecord>)],
    ids: &[Vec<u16>],
) -> Result<(), BagError> {
    let exp = &cfg.experiment;
    let mut clock = SimClock::default();
    let (t, stamp) = clock.tick(0);
    bag.write(&Topic::Layout.absolute(), t, &from_core::layout(exp, stamp))?;
    bag.write(&Topic::Markers.absolute(), t, &maze_markers(&exp.maze, stamp))?;
    bag.write(&Topic::Parameters.absolute(), t, &from_core::parameters(cfg))?;
    for (run, records) in runs {
        for rec in records {
            write_trial(bag, exp, (*run, rec), ids, &mut clock)?;
        }
    }
    Ok(())
}

fn write_trial(
    bag: &mut BagWriter,
    exp: &Experiment,
    (run, rec): (usize, &TrialRecord),
    ids: &[Vec<u16>],
    clock: &mut SimClock,
) -> Result<(), BagError> {
    let steps = rec.play.steps.iter().map(Vec::len).min().unwrap_or(0);
    for step in 0..steps {
        let (t, stamp) = clock.tick(10_000_000);
        let state = from_core::step_state(run, rec, step);
        bag.write(&Topic::State.absolute(), t, &boundary::world_state(&state, stamp))?;
        for (&seat, &cell) in exp.seats().iter().zip(&state.cells) {
            let (t, stamp) = clock.tick(1_000);
            bag.write(&Topic::Pose(seat).absolute(), t, &agent_pose(&exp.maze.grid, cell, stamp))?;
        }
        for (i, &seat) in exp.seats().iter().enumerate() {
            let s = &rec.play.steps[i][step];
            let (t, stamp) = clock.tick(1_000);
            let action = from_core::seat_action(seat, state.key, s);
            bag.write(&Topic::Action.absolute(), t, &boundary::action(&action, stamp))?;
            let agent = &rec.agents[i];
            let prior = (agent.goal, agent.prior_belief.as_slice());
            let diag = from_core::diagnostics(seat, state.key, prior, s, &ids[i], stamp);
            bag.write(&Topic::Diagnostics(seat).absolute(), t, &diag)?;
        }
    }
    let (t, stamp) = clock.tick(10_000_000);
    bag.write(&Topic::Outcome.absolute(), t, &boundary::outcome(&from_core::trial_end(run, rec), stamp))
}
