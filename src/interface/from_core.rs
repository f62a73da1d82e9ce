//! Messages and protocol values built from the core's records, shared by the nodes and the
//! offline bag writer.

use super::{AgentDiagnostics, MazeLayout, Time};
use crate::dyad::{Experiment, StepRecord, TrialRecord};
use crate::maze::model::{factor, modality};
use crate::maze::{Cell, Goal, JointAction, Seat};
use crate::protocol::{SeatAction, StepKey, StepState, TrialEnd, TrialKey};

/// The latched `world/parameters`: the run's provenance as JSON.
pub fn parameters(cfg: &crate::config::ExperimentConfig) -> super::std_types::StdString {
    super::std_types::StdString { data: crate::output::provenance::Provenance::of(cfg).parameters_json() }
}

/// The layout message of an experiment.
pub fn layout(exp: &Experiment, stamp: Time) -> MazeLayout {
    let g = &exp.maze.grid;
    MazeLayout {
        stamp,
        experiment: exp.name.clone(),
        n_rows: g.n_rows() as u32,
        n_cols: g.n_cols() as u32,
        rows: g.rows(),
        red_goal: exp.maze.red.number() as u16,
        blue_goal: exp.maze.blue.number() as u16,
        corridor: exp.maze.corridor.iter().map(|c| c.number() as u16).collect(),
        agent_names: exp.seats().iter().map(|s| s.name().to_string()).collect(),
        agent_starts: exp.agents.iter().map(|a| a.start.number() as u16).collect(),
    }
}

/// The action a step record answers with.
pub fn seat_action(seat: Seat, key: StepKey, s: &StepRecord) -> SeatAction {
    let joint = JointAction::from_index(s.action).unwrap_or(JointAction::WAIT);
    SeatAction { seat, key, r#move: joint.own, predicted_other: Some(joint.other) }
}

/// An agent's diagnostics for its step record; `ids` maps plan indices to plan numbers.
pub fn diagnostics(
    seat: Seat,
    key: StepKey,
    (goal, prior): (Goal, &[f64]),
    s: &StepRecord,
    ids: &[u16],
    stamp: Time,
) -> AgentDiagnostics {
    let d = &s.decision;
    let fill = |src: &[f64], dst: &mut [f64]| dst.iter_mut().zip(src).for_each(|(a, b)| *a = *b);
    let (mut belief, mut trial_prior, mut marginal) = ([0.0; 4], [0.0; 4], [0.0; 25]);
    fill(&d.posterior[factor::CONTEXT], &mut belief);
    fill(prior, &mut trial_prior);
    fill(&d.action_marginal, &mut marginal);
    AgentDiagnostics {
        stamp,
        agent: seat.name().to_string(),
        run: key.trial.run,
        trial: key.trial.trial,
        step: key.step,
        goal: goal.name().to_string(),
        trial_prior,
        context_belief: belief,
        precision: d.precision,
        allowed_policies: d.allowed.iter().map(|&k| ids.get(k).copied().unwrap_or(0)).collect(),
        policy_values: d.values.iter().map(|v| v.g).collect(),
        policy_risk: d.values.iter().map(|v| v.risk).collect(),
        policy_ambiguity: d.values.iter().map(|v| v.ambiguity).collect(),
        policy_posterior: d.pi.clone(),
        action_marginal: marginal,
        joint_action: s.action as u8 + 1,
    }
}

/// The world state at step `t` (0-based) of an offline trial.
pub fn step_state(run: usize, rec: &TrialRecord, t: usize) -> StepState {
    let steps = &rec.play.steps;
    StepState {
        key: step_key(run, rec, t),
        cells: steps.iter().map(|s| Cell::from_index(s[t].state[factor::OWN])).collect(),
        observed: steps.iter().map(|s| Cell::from_index(s[t].observations[modality::OWN])).collect(),
        last_moves: steps
            .iter()
            .map(|s| if t == 0 { None } else { JointAction::from_index(s[t - 1].action).map(|j| j.own) })
            .collect(),
    }
}

/// Run, trial and step `t` (0-based) of an offline trial.
pub fn step_key(run: usize, rec: &TrialRecord, t: usize) -> StepKey {
    StepKey { trial: TrialKey::new(run as u32, rec.trial as u32), step: t as u32 + 1 }
}

/// How an offline trial ended.
pub fn trial_end(run: usize, rec: &TrialRecord) -> TrialEnd {
    TrialEnd {
        key: TrialKey::new(run as u32, rec.trial as u32),
        result: rec.play.outcome,
        steps: rec.play.t_end,
        final_cells: rec.play.final_positions.clone(),
        reason: None,
    }
}
