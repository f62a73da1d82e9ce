//! `simulate --bag`: the messages a distributed run would carry, on the same topics, written
//! straight into a bag on a simulated clock (10 ms per step), without DDS.

use super::{BagError, BagWriter};
use crate::config::ExperimentConfig;
use crate::dyad::TrialRecord;
use crate::interface::from_core;
use crate::interface::std_types::{agent_pose, maze_markers};
use crate::interface::Time;
use crate::maze::{Cell, Seat};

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
/// as the world and agent nodes publish them.
pub fn write_runs(
    bag: &mut BagWriter,
    cfg: &ExperimentConfig,
    runs: &[(usize, Vec<TrialRecord>)],
    ids: [&[u16]; 2],
) -> Result<(), BagError> {
    let exp = &cfg.experiment;
    let mut clock = SimClock::default();
    let (t, stamp) = clock.tick(0);
    bag.write("/maze/layout", t, &from_core::layout(exp, &cfg.raw.maze.rows, stamp))?;
    bag.write("/maze/markers", t, &maze_markers(&exp.maze, stamp))?;
    bag.write("/world/parameters", t, &from_core::parameters(cfg))?;
    for (run, records) in runs {
        for rec in records {
            let steps = rec.play.steps[0].len().min(rec.play.steps[1].len());
            for step in 0..steps {
                let (t, stamp) = clock.tick(10_000_000);
                let state = from_core::world_state(*run, rec, step, stamp);
                bag.write("/world/state", t, &state)?;
                for (seat, &cell) in Seat::BOTH.iter().zip(&state.cells) {
                    let (t, stamp) = clock.tick(1_000);
                    let pose = agent_pose(&exp.maze.grid, Cell::from_index(usize::from(cell) - 1), stamp);
                    bag.write(&format!("/agents/{}/pose", seat.name()), t, &pose)?;
                }
                for seat in Seat::BOTH {
                    let i = seat.index();
                    let s = &rec.play.steps[i][step];
                    let (t, stamp) = clock.tick(1_000);
                    bag.write("/agents/action", t, &from_core::action(seat, (*run, rec.trial), s, stamp))?;
                    let agent = &rec.agents[i];
                    let diag = from_core::diagnostics(
                        seat,
                        (*run, rec.trial),
                        (agent.goal, &agent.prior_belief),
                        s,
                        ids[i],
                        stamp,
                    );
                    bag.write(&format!("/agents/{}/diagnostics", seat.name()), t, &diag)?;
                }
            }
            let (t, stamp) = clock.tick(10_000_000);
            bag.write("/world/outcome", t, &from_core::outcome(*run, rec, stamp))?;
        }
    }
    Ok(())
}
