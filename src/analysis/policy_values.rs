//! Deterministic analyses at trial 1, step 1: policy values of one agent (Fig. S1, S5, M6) and
//! the leader's signalling sweep over its belief (Fig. 7B, MODEL.md §13.2, M8).

use super::metrics::plan_classes;
use crate::dyad::Experiment;
use crate::engine::numeric::{entropy_bits, softmax};
use crate::engine::{decide, Decision, StepInput, Workspace};
use crate::error::ModelError;
use crate::maze::{build_agent_model, Context, Goal, PlanClass, Role, Seat};

/// An agent's trial-1, step-1 decision with the context it was computed in.
#[derive(Debug, Clone)]
pub struct FirstStep {
    /// Whose.
    pub seat: Seat,
    /// The goal its model was built with.
    pub goal: Goal,
    /// The belief used (prior and build belief).
    pub belief: [f64; 4],
    /// The decision.
    pub decision: Decision,
    /// Plan ids in table order.
    pub plan_ids: Vec<u16>,
    /// Plan classes for this seat.
    pub classes: Vec<PlanClass>,
}

/// The goal a follower's model uses when no sample is drawn: the shared goal with the larger
/// belief, ties going to blue (MODEL.md §13.1: at m ≤ 0.5 the values do not depend on it).
pub fn deterministic_goal(exp: &Experiment, seat: Seat, belief: &[f64; 4]) -> Goal {
    match exp.agent(seat).role {
        Role::Leader => exp.leader_goal(),
        Role::Follower if belief[Context::RR.index()] > belief[Context::BB.index()] => Goal::Red,
        Role::Follower => Goal::Blue,
    }
}

/// Builds `seat`'s model from `belief` (or its initial belief) and decides at t = 1.
pub fn first_step(
    exp: &Experiment,
    seat: Seat,
    belief: Option<[f64; 4]>,
    goal: Option<Goal>,
) -> Result<FirstStep, ModelError> {
    let setup = exp.agent(seat);
    let belief = belief.unwrap_or(setup.initial_belief);
    let goal = goal.unwrap_or_else(|| deterministic_goal(exp, seat, &belief));
    let built = build_agent_model(&exp.maze, &exp.agent_build(seat, goal, &belief, &belief), &exp.variant)?;
    let state = [setup.start.index(), built.true_context.index(), exp.agent(seat.other()).start.index()];
    let obs = [0; 4];
    let input = StepInput { t: 0, observations: &obs, process_state: &state, previous: None, history: &[] };
    let decision = decide(&built.model, &input, &mut Workspace::default());
    let table = built.model.policies();
    Ok(FirstStep {
        seat,
        goal,
        belief,
        decision,
        plan_ids: (0..table.len()).map(|k| table.id(k)).collect(),
        classes: plan_classes(exp, seat),
    })
}

/// One row of the signalling sweep (MODEL.md §13.2).
#[derive(Debug, Clone, PartialEq)]
pub struct SweepRow {
    /// Belief that the follower heads for the other goal.
    pub a: f64,
    /// Entropy of the leader's belief (bits).
    pub entropy_bits: f64,
    /// Σ softmax(G) over the long plans, precision 1 (the authors' M8).
    pub softmax_long: f64,
    /// Posterior mass on the long plans (with the model's precision).
    pub posterior_long: f64,
    /// Best long G.
    pub best_long_g: f64,
    /// Best short (pragmatic, straight through the corridor) G.
    pub best_short_g: f64,
    /// Best plan overall (id).
    pub best_plan: u16,
    /// Precision.
    pub precision: f64,
}

impl SweepRow {
    /// The CSV header of [`SweepRow::csv_line`].
    pub const CSV_HEADER: &'static str =
        "a,entropy_bits,softmax_long,posterior_long,best_long_g,best_short_g,best_plan,precision";

    /// The row as CSV (shortest round-trip floats).
    pub fn csv_line(&self) -> String {
        format!(
            "{},{},{},{},{},{},{},{}",
            self.a,
            self.entropy_bits,
            self.softmax_long,
            self.posterior_long,
            self.best_long_g,
            self.best_short_g,
            self.best_plan,
            self.precision
        )
    }
}

/// The default belief grid of MODEL.md §13.2.
pub const SWEEP_GRID: [f64; 14] = [0.9, 0.8, 0.7, 0.6, 0.5, 0.45, 0.4, 0.35, 0.3, 0.25, 0.2, 0.15, 0.1, 0.05];

/// The belief of a leader at sweep point `a`: red (0, 0, a, 1−a), blue (1−a, a, 0, 0).
pub fn leader_belief(goal: Goal, a: f64) -> [f64; 4] {
    match goal {
        Goal::Red => [0.0, 0.0, a, 1.0 - a],
        Goal::Blue => [1.0 - a, a, 0.0, 0.0],
    }
}

/// The sweep for a leading `seat`.
pub fn signalling_sweep(exp: &Experiment, seat: Seat, grid: &[f64]) -> Result<Vec<SweepRow>, ModelError> {
    if exp.agent(seat).role != Role::Leader {
        return Err(ModelError::Invalid(format!("the {} agent is not a leader in this experiment", seat.name())));
    }
    grid.iter()
        .map(|&a| {
            let belief = leader_belief(exp.leader_goal(), a);
            let fs = first_step(exp, seat, Some(belief), None)?;
            let d = &fs.decision;
            let g: Vec<f64> = d.values.iter().map(|v| v.g).collect();
            let soft = softmax(&g);
            let mut row = SweepRow {
                a,
                entropy_bits: entropy_bits(&belief),
                softmax_long: 0.0,
                posterior_long: 0.0,
                best_long_g: f64::NEG_INFINITY,
                best_short_g: f64::NEG_INFINITY,
                best_plan: 0,
                precision: d.precision,
            };
            let mut best = f64::NEG_INFINITY;
            for (i, &k) in d.allowed.iter().enumerate() {
                match fs.classes[k] {
                    PlanClass::Long => {
                        row.softmax_long += soft[i];
                        row.posterior_long += d.pi[i];
                        row.best_long_g = row.best_long_g.max(g[i]);
                    }
                    PlanClass::Short => row.best_short_g = row.best_short_g.max(g[i]),
                    _ => {}
                }
                if g[i] > best {
                    best = g[i];
                    row.best_plan = fs.plan_ids[k];
                }
            }
            Ok(row)
        })
        .collect()
}
