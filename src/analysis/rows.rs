//! Rebuilding `trials.csv` from messages (the world node's stream, or a bag): the world's view
//! of each trial plus the agents' diagnostics, through the same metrics as `simulate`.

use super::metrics::{metrics_from_views, AgentTrialView, FirstStepView};
use crate::dyad::{Experiment, TrialResult};
use crate::interface::boundary::SeatDiagnostics;
use crate::maze::policies::{plan_class, planning_library};
use crate::maze::{Cell, PlanClass, Seat};
use crate::output::trials_csv;
use crate::protocol::{FailReason, TrialEnd, TrialKey};
use std::collections::BTreeMap;

/// What the world saw of one trial.
#[derive(Debug, Clone)]
pub struct PlayedTrial {
    /// Run and trial.
    pub key: TrialKey,
    /// Joint goal reached, or failure.
    pub result: TrialResult,
    /// Steps executed.
    pub t_end: usize,
    /// Cells visited per seat, start first.
    pub paths: Vec<Vec<Cell>>,
    /// Why it failed besides the goal test.
    pub reason: Option<FailReason>,
}

impl PlayedTrial {
    /// A trial from its end and the paths the world saw.
    pub fn new(end: &TrialEnd, paths: Vec<Vec<Cell>>) -> Self {
        Self { key: end.key, result: end.result, t_end: end.steps, paths, reason: end.reason.clone() }
    }
}

#[derive(Debug, Clone, Default)]
struct AgentParts {
    goal: Option<&'static str>,
    prior: Option<[f64; 4]>,
    first: Option<FirstStepView>,
    step2: Option<Vec<f64>>,
}

/// The agents' diagnostics the world needs for the agent-side columns of `trials.csv`.
pub struct Diagnostics {
    seats: Vec<Seat>,
    index_of: BTreeMap<u16, usize>,
    classes: [Vec<PlanClass>; 2],
    parts: BTreeMap<(TrialKey, Seat), AgentParts>,
}

impl Diagnostics {
    /// For `exp`'s plan libraries.
    pub fn new(exp: &Experiment) -> Self {
        // Ids of the widest library any agent may plan with (the receding one contains the
        // reference plans first).
        let library = planning_library(&exp.plans, true);
        let classes = Seat::BOTH.map(|seat| {
            library
                .iter()
                .map(|p| plan_class(&exp.maze.grid, exp.agent(seat).start, p.moves(seat), &exp.maze.corridor))
                .collect()
        });
        let index_of = library.iter().enumerate().map(|(i, p)| (p.id, i)).collect();
        Self { seats: exp.seats().to_vec(), index_of, classes, parts: BTreeMap::new() }
    }

    /// Takes one agent's diagnostics of one step, received on `from`'s topic; false (and
    /// ignored) when the message names another seat.
    pub fn add(&mut self, from: Seat, d: &SeatDiagnostics) -> bool {
        if d.seat != from {
            return false;
        }
        let entry = self.parts.entry((d.key.trial, d.seat)).or_default();
        match d.key.step {
            1 => {
                entry.goal = Some(d.goal.name());
                entry.prior = Some(d.trial_prior);
                let allowed: Option<Vec<usize>> =
                    d.allowed_policies.iter().map(|id| self.index_of.get(id).copied()).collect();
                entry.first = allowed.map(|allowed| FirstStepView {
                    allowed,
                    pi: d.policy_posterior.clone(),
                    g: d.policy_values.clone(),
                });
            }
            2 => entry.step2 = Some(d.context_belief.to_vec()),
            _ => {}
        }
        true
    }

    /// Whether a played trial has every agent's first (and second) step.
    pub fn is_complete(&self, p: &PlayedTrial) -> bool {
        self.seats.iter().all(|&s| {
            self.parts.get(&(p.key, s)).is_some_and(|a| a.first.is_some() && (p.t_end < 2 || a.step2.is_some()))
        })
    }

    /// Whether every played trial has every agent's first (and second) step.
    pub fn complete(&self, played: &[PlayedTrial]) -> bool {
        played.iter().all(|p| self.is_complete(p))
    }

    /// The `trials.csv` row of one trial (agent columns missing where no diagnostics came).
    pub fn row(&self, exp: &Experiment, p: &PlayedTrial) -> String {
        let views = Seat::BOTH.map(|s| {
            let a = self.parts.get(&(p.key, s)).cloned().unwrap_or_default();
            AgentTrialView {
                path: p.paths.get(s.index()).cloned().unwrap_or_default(),
                goal: a.goal.unwrap_or("unknown"),
                prior: a.prior.unwrap_or([f64::NAN; 4]),
                first_step: a.first,
                context_step2: a.step2,
            }
        });
        let (run, trial) = (p.key.run as usize, p.key.trial as usize);
        let mut m = metrics_from_views(exp, (run, trial, p.result.name(), p.t_end), views, &self.classes);
        m.unplayed = p.reason.is_some();
        trials_csv::row_line(&m)
    }

    /// `trials.csv` in `simulate`'s format, and `outcomes.csv` with the failure reasons.
    pub fn rows(&self, exp: &Experiment, played: &[PlayedTrial]) -> (String, String) {
        let mut csv = trials_csv::header_line();
        let mut outcomes = OUTCOMES_HEADER.to_string();
        for p in played {
            csv.push_str(&self.row(exp, p));
            outcomes.push_str(&outcome_line(p));
        }
        (csv, outcomes)
    }
}

/// The header of `outcomes.csv`.
pub const OUTCOMES_HEADER: &str = "run,trial,outcome,steps,reason\n";

/// The `outcomes.csv` line of a trial: the world's own record, complete when the trial ends.
pub fn outcome_line(p: &PlayedTrial) -> String {
    let reason = p.reason.as_ref().map(ToString::to_string).unwrap_or_default();
    format!("{},{},{},{},{reason}\n", p.key.run, p.key.trial, p.result.name(), p.t_end)
}
