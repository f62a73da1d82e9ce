//! `simulate --bag`: the messages a distributed run would carry, on the same topics, written
//! straight into a bag on a simulated clock (10 ms per step), without DDS. The clock starts
//! when `simulate` ran (or at `--bag-start`), so players and Foxglove show a real date.

use super::{BagError, BagWriter};
use crate::config::ExperimentConfig;
use crate::dyad::{Experiment, TrialRecord};
use crate::interface::std_types::{agent_pose, maze_markers};
use crate::interface::topics::Topic;
use crate::interface::{boundary, from_core, Time};

/// A simulated clock: from a start time, 10 ms per step, 1 µs between messages.
#[derive(Debug, Clone, Copy)]
pub struct SimClock {
    now: u64,
}

impl SimClock {
    /// A clock whose first message is at `start_ns` (Unix time, ns).
    pub fn starting_at(start_ns: u64) -> Self {
        Self { now: start_ns }
    }

    fn tick(&mut self, ns: u64) -> (u64, Time) {
        self.now += ns;
        (self.now, Time::from_nanos(self.now))
    }
}

/// Writes the latched layout, markers and parameters at `start_ns`, then every trial of every
/// run in order, as the world and agent nodes publish them. `ids[seat]` maps the seat's plan indices to plan
/// numbers.
pub fn write_runs(
    bag: &mut BagWriter,
    cfg: &ExperimentConfig,
    runs: &[(usize, Vec<TrialRecord>)],
    ids: &[Vec<u16>],
    start_ns: u64,
) -> Result<(), BagError> {
    let exp = &cfg.experiment;
    let mut clock = SimClock::starting_at(start_ns);
    let (t, stamp) = clock.tick(0);
    bag.write(&Topic::Layout.absolute(), t, &from_core::layout(exp, stamp))?;
    bag.write(&Topic::Markers.absolute(), t, &maze_markers(&exp.maze, stamp))?;
    bag.write(&Topic::Parameters.absolute(), t, &from_core::parameters(cfg))?;
    let names = Names::of(exp);
    for (run, records) in runs {
        for rec in records {
            write_trial(bag, exp, (*run, rec), ids, (&names, &mut clock))?;
        }
    }
    Ok(())
}

/// The recorded names of a trial's topics, made once.
struct Names {
    state: String,
    action: String,
    outcome: String,
    poses: Vec<String>,
    diagnostics: Vec<String>,
}

impl Names {
    fn of(exp: &Experiment) -> Self {
        Self {
            state: Topic::State.absolute(),
            action: Topic::Action.absolute(),
            outcome: Topic::Outcome.absolute(),
            poses: exp.seats().iter().map(|&s| Topic::Pose(s).absolute()).collect(),
            diagnostics: exp.seats().iter().map(|&s| Topic::Diagnostics(s).absolute()).collect(),
        }
    }
}

fn write_trial(
    bag: &mut BagWriter,
    exp: &Experiment,
    (run, rec): (usize, &TrialRecord),
    ids: &[Vec<u16>],
    (names, clock): (&Names, &mut SimClock),
) -> Result<(), BagError> {
    let steps = rec.play.steps.iter().map(Vec::len).min().unwrap_or(0);
    for step in 0..steps {
        let (t, stamp) = clock.tick(10_000_000);
        let state = from_core::step_state(run, rec, step);
        bag.write(&names.state, t, &boundary::world_state(&state, stamp))?;
        for (name, &cell) in names.poses.iter().zip(&state.cells) {
            let (t, stamp) = clock.tick(1_000);
            bag.write(name, t, &agent_pose(&exp.maze.grid, cell, stamp))?;
        }
        for (i, &seat) in exp.seats().iter().enumerate() {
            let s = &rec.play.steps[i][step];
            let (t, stamp) = clock.tick(1_000);
            let action = from_core::seat_action(seat, state.key, s);
            bag.write(&names.action, t, &boundary::action(&action, stamp))?;
            let agent = &rec.agents[i];
            let prior = (agent.goal, agent.prior_belief.as_slice());
            let diag = from_core::diagnostics(seat, state.key, prior, s, &ids[i], stamp);
            bag.write(&names.diagnostics[i], t, &diag)?;
        }
    }
    let (t, stamp) = clock.tick(10_000_000);
    bag.write(&names.outcome, t, &boundary::outcome(&from_core::trial_end(run, rec), stamp))
}
