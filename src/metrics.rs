//! Per-trial metrics of MODEL.md §12 (M1, M2, M4, M5, M7, M10) computed from trial records.

use crate::dyad::{Experiment, TrialRecord};
use crate::maze::model::factor;
use crate::maze::policies::plan_class;
use crate::maze::{Cell, PlanClass, Seat};
use crate::numeric::{entropy_bits, kl_divergence};

/// The M2 strategy class of a trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PathClass {
    /// Never visits the corridor (includes never moving).
    Long,
    /// Visits a corridor cell.
    Short,
}

impl PathClass {
    /// `long` or `short`.
    pub fn name(self) -> &'static str {
        match self {
            PathClass::Long => "long",
            PathClass::Short => "short",
        }
    }
}

/// One agent's metrics in one trial.
#[derive(Debug, Clone, PartialEq)]
pub struct AgentMetrics {
    /// Own positions `s1[1..=min(t_end + 1, T)]`.
    pub path: Vec<Cell>,
    /// M2 class.
    pub class: PathClass,
    /// Left the start and never visited the corridor.
    pub perimeter: bool,
    /// Goal used by the model.
    pub goal: &'static str,
    /// Trial-start belief `d2` (M5).
    pub prior: [f64; 4],
    /// Its entropy in bits (M10).
    pub entropy_bits: f64,
    /// First-step posterior mass on the agent's long plans.
    pub first_p_long: f64,
    /// First-step best G among long plans (M7), if any is allowed.
    pub best_long_g: Option<f64>,
    /// First-step best G among short plans (straight through the corridor).
    pub best_short_g: Option<f64>,
    /// Context posterior at step 2, if the trial had one.
    pub posterior_step2: Option<Vec<f64>>,
}

/// Metrics of one trial.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialMetrics {
    /// 1-based run.
    pub run: usize,
    /// 1-based trial.
    pub trial: usize,
    /// `red`, `blue` or `fail`.
    pub outcome: &'static str,
    /// Steps executed.
    pub t_end: usize,
    /// Per seat.
    pub agents: [AgentMetrics; 2],
    /// M4: KL(white ‖ grey) of the step-2 context posteriors (nats).
    pub kl_step2: Option<f64>,
    /// KL between the trial-start priors `D2` (with p0), MODEL.md §15 row 25.
    pub kl_prior: f64,
}

/// The class of every plan `seat` plans with (in its policy table's order).
pub fn plan_classes(exp: &Experiment, seat: Seat) -> Vec<PlanClass> {
    let start = exp.agent(seat).start;
    let receding = exp.variant.policy_filter == crate::engine::PolicyFilter::RecedingHorizon;
    crate::maze::policies::planning_library(&exp.plans, receding)
        .iter()
        .map(|p| plan_class(&exp.maze.grid, start, p.moves(seat), &exp.maze.corridor))
        .collect()
}

/// Computes the metrics of one trial.
pub fn trial_metrics(exp: &Experiment, run: usize, record: &TrialRecord, classes: &[Vec<PlanClass>; 2]) -> TrialMetrics {
    let horizon = exp.horizon();
    let agents = Seat::BOTH.map(|seat| {
        let i = seat.index();
        let steps = &record.play.steps[i];
        let start = exp.agent(seat).start;
        // The executed path is the sequence of own process positions.
        let mut cells: Vec<Cell> = steps.iter().map(|s| Cell::from_index(s.state[factor::OWN])).collect();
        if let Some(next) = steps.last().and_then(|s| s.next_state) {
            cells.push(Cell::from_index(next[factor::OWN]));
        }
        cells.truncate(horizon.min(record.play.t_end + 1));
        let in_corridor = cells.iter().any(|c| exp.maze.corridor.contains(c));
        let moved = cells.iter().any(|&c| c != start);
        let mut prior = [0.0; 4];
        prior.iter_mut().zip(&record.agents[i].prior_belief).for_each(|(d, s)| *d = *s);
        let first = steps.first().map(|s| &s.decision);
        let mut p_long = 0.0;
        let (mut best_long, mut best_short): (Option<f64>, Option<f64>) = (None, None);
        if let Some(d) = first {
            for ((&k, &pi), v) in d.allowed.iter().zip(&d.pi).zip(&d.values) {
                match classes[i][k] {
                    PlanClass::Long => {
                        p_long += pi;
                        best_long = Some(best_long.map_or(v.g, |b| b.max(v.g)));
                    }
                    PlanClass::Short => best_short = Some(best_short.map_or(v.g, |b| b.max(v.g))),
                    _ => {}
                }
            }
        }
        AgentMetrics {
            class: if in_corridor { PathClass::Short } else { PathClass::Long },
            perimeter: moved && !in_corridor,
            path: cells,
            goal: record.agents[i].goal.name(),
            entropy_bits: entropy_bits(&prior),
            prior,
            first_p_long: p_long,
            best_long_g: best_long,
            best_short_g: best_short,
            posterior_step2: steps.get(1).map(|s| s.decision.posterior[factor::CONTEXT].clone()),
        }
    });
    let kl_step2 = match (&agents[0].posterior_step2, &agents[1].posterior_step2) {
        (Some(a), Some(b)) => Some(kl_divergence(a, b)),
        _ => None,
    };
    let kl_prior = kl_divergence(&record.agents[0].priors[factor::CONTEXT], &record.agents[1].priors[factor::CONTEXT]);
    TrialMetrics {
        run,
        trial: record.trial,
        outcome: record.play.outcome.name(),
        t_end: record.play.t_end,
        agents,
        kl_step2,
        kl_prior,
    }
}
