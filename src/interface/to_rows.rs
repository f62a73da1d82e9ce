//! Rebuilding `trials.csv` from messages (the world node's stream, or a bag): the world's view
//! of each trial plus both agents' diagnostics, through the same metrics as `simulate`.

use super::AgentDiagnostics;
use crate::dyad::Experiment;
use crate::maze::policies::{plan_class, planning_library};
use crate::maze::{Cell, PlanClass, Seat};
use crate::metrics::{metrics_from_views, AgentTrialView, FirstStepView};
use crate::output::trials_csv;
use std::collections::BTreeMap;

/// What the world saw of one trial.
#[derive(Debug, Clone)]
pub struct PlayedTrial {
    /// Run.
    pub run: u32,
    /// Trial.
    pub trial: u32,
    /// `red`, `blue` or `fail`.
    pub outcome: &'static str,
    /// Steps executed.
    pub t_end: usize,
    /// Cells visited per seat, start first.
    pub paths: [Vec<Cell>; 2],
    /// Why it failed (empty otherwise).
    pub reason: String,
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
    index_of: BTreeMap<u16, usize>,
    classes: [Vec<PlanClass>; 2],
    parts: BTreeMap<(u32, u32, usize), AgentParts>,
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
        Self { index_of, classes, parts: BTreeMap::new() }
    }

    /// Takes one diagnostics message of `seat` (invalid ones are ignored).
    pub fn add(&mut self, seat: usize, d: &AgentDiagnostics) {
        if d.validate().is_err() || d.agent != Seat::BOTH[seat].name() {
            return;
        }
        let entry = self.parts.entry((d.run, d.trial, seat)).or_default();
        match d.step {
            1 => {
                entry.goal = Some(if d.goal == "red" { "red" } else { "blue" });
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
    }

    /// Whether every played trial has both agents' first (and second) step.
    pub fn complete(&self, played: &[PlayedTrial]) -> bool {
        played.iter().all(|p| {
            (0..2).all(|s| {
                self.parts
                    .get(&(p.run, p.trial, s))
                    .is_some_and(|a| a.first.is_some() && (p.t_end < 2 || a.step2.is_some()))
            })
        })
    }

    /// `trials.csv` in `simulate`'s format, and `outcomes.csv` with the failure reasons.
    pub fn rows(&self, exp: &Experiment, played: &[PlayedTrial]) -> (String, String) {
        let mut csv = trials_csv::header_line();
        let mut outcomes = String::from("run,trial,outcome,steps,reason\n");
        for p in played {
            let views = [0usize, 1].map(|s| {
                let a = self.parts.get(&(p.run, p.trial, s)).cloned().unwrap_or_default();
                AgentTrialView {
                    path: p.paths[s].clone(),
                    goal: a.goal.unwrap_or("unknown"),
                    prior: a.prior.unwrap_or([f64::NAN; 4]),
                    first_step: a.first,
                    context_step2: a.step2,
                }
            });
            let m =
                metrics_from_views(exp, (p.run as usize, p.trial as usize, p.outcome, p.t_end), views, &self.classes);
            csv.push_str(&trials_csv::row_line(&m));
            outcomes.push_str(&format!("{},{},{},{},{}\n", p.run, p.trial, p.outcome, p.t_end, p.reason));
        }
        (csv, outcomes)
    }
}
