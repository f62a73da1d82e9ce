//! Per-trial metrics of MODEL.md §12 (M1, M2, M4, M5, M7, M10) computed from trial records.

use crate::dyad::{Experiment, TrialRecord};
use crate::engine::numeric::{entropy_bits, kl_divergence};
use crate::maze::model::factor;
use crate::maze::policies::plan_class;
use crate::maze::{Cell, PlanClass, Seat};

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
    /// The trial failed for another reason than the goal test (a seat did not answer): its
    /// path class and beliefs mean nothing, and `trials.csv` leaves them empty.
    pub unplayed: bool,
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

/// The first decision of a trial, as the metrics need it.
#[derive(Debug, Clone, PartialEq)]
pub struct FirstStepView {
    /// Allowed plans (indices into the agent's plan library).
    pub allowed: Vec<usize>,
    /// Their posterior.
    pub pi: Vec<f64>,
    /// Their values G.
    pub g: Vec<f64>,
}

/// What one agent's metrics in one trial are computed from: a trial record offline, messages
/// in a distributed run.
#[derive(Debug, Clone, PartialEq)]
pub struct AgentTrialView {
    /// Own positions from the start, one per executed step plus the final one.
    pub path: Vec<Cell>,
    /// Goal the model used (`red`, `blue`, or `unknown` for a participant outside the model).
    pub goal: &'static str,
    /// Trial-start belief `d2`.
    pub prior: [f64; 4],
    /// First decision, if known.
    pub first_step: Option<FirstStepView>,
    /// Context posterior at step 2, if known.
    pub context_step2: Option<Vec<f64>>,
}

/// Computes the metrics of one trial from both agents' views.
pub fn metrics_from_views(
    exp: &Experiment,
    (run, trial, outcome, t_end): (usize, usize, &'static str, usize),
    views: [AgentTrialView; 2],
    classes: &[Vec<PlanClass>; 2],
) -> TrialMetrics {
    let horizon = exp.horizon();
    let priors = [0, 1].map(|i| crate::maze::model::prior_from(&views[i].prior).0);
    let agents = Seat::BOTH.map(|seat| {
        let i = seat.index();
        let v = &views[i];
        let start = exp.agent(seat).start;
        let mut cells = v.path.clone();
        cells.truncate(horizon.min(t_end + 1));
        let in_corridor = cells.iter().any(|c| exp.maze.corridor.contains(c));
        let moved = cells.iter().any(|&c| c != start);
        let mut p_long = 0.0;
        let (mut best_long, mut best_short): (Option<f64>, Option<f64>) = (None, None);
        if let Some(d) = &v.first_step {
            for ((&k, &pi), &g) in d.allowed.iter().zip(&d.pi).zip(&d.g) {
                match classes[i].get(k) {
                    Some(PlanClass::Long) => {
                        p_long += pi;
                        best_long = Some(best_long.map_or(g, |b| b.max(g)));
                    }
                    Some(PlanClass::Short) => best_short = Some(best_short.map_or(g, |b| b.max(g))),
                    _ => {}
                }
            }
        } else {
            p_long = f64::NAN;
        }
        AgentMetrics {
            class: if in_corridor { PathClass::Short } else { PathClass::Long },
            perimeter: moved && !in_corridor,
            path: cells,
            goal: v.goal,
            entropy_bits: entropy_bits(&v.prior),
            prior: v.prior,
            first_p_long: p_long,
            best_long_g: best_long,
            best_short_g: best_short,
            posterior_step2: v.context_step2.clone(),
        }
    });
    let kl_step2 = match (&agents[0].posterior_step2, &agents[1].posterior_step2) {
        (Some(a), Some(b)) => Some(kl_divergence(a, b)),
        _ => None,
    };
    let kl_prior = kl_divergence(&priors[0], &priors[1]);
    TrialMetrics { run, trial, outcome, t_end, agents, kl_step2, kl_prior, unplayed: false }
}

/// Computes the metrics of one trial of an offline run.
pub fn trial_metrics(
    exp: &Experiment,
    run: usize,
    record: &TrialRecord,
    classes: &[Vec<PlanClass>; 2],
) -> TrialMetrics {
    let views = [0, 1].map(|i| {
        let steps = &record.play.steps[i];
        let mut path: Vec<Cell> = steps.iter().map(|s| Cell::from_index(s.state[factor::OWN])).collect();
        if let Some(next) = steps.last().and_then(|s| s.next_state) {
            path.push(Cell::from_index(next[factor::OWN]));
        }
        let mut prior = [0.0; 4];
        prior.iter_mut().zip(&record.agents[i].prior_belief).for_each(|(d, s)| *d = *s);
        AgentTrialView {
            path,
            goal: record.agents[i].goal.name(),
            prior,
            first_step: steps.first().map(|s| FirstStepView {
                allowed: s.decision.allowed.clone(),
                pi: s.decision.pi.clone(),
                g: s.decision.values.iter().map(|v| v.g).collect(),
            }),
            context_step2: steps.get(1).map(|s| s.decision.posterior[factor::CONTEXT].clone()),
        }
    });
    metrics_from_views(exp, (run, record.trial, record.play.outcome.name(), record.play.t_end), views, classes)
}
