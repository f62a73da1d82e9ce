//! Messages built from the core's records, shared by the nodes and the offline bag writer.

use super::{AgentAction, AgentDiagnostics, MazeLayout, Time, TrialOutcome, WorldState};
use crate::dyad::{Experiment, StepRecord, TrialRecord};
use crate::maze::model::factor;
use crate::maze::{Goal, JointAction, Seat};

/// The latched `world/parameters`: the run's config (as parsed, overrides applied), seed,
/// runs, crate version and RNG, as JSON. `config_file` names where it came from.
pub fn parameters(cfg: &crate::config::ExperimentConfig) -> super::std_types::StdString {
    let json = serde_json::json!({
        "config_file": cfg.file.display().to_string(),
        "config": cfg.raw,
        "experiment": cfg.experiment,
        "seed": cfg.raw.seed,
        "runs": cfg.raw.runs,
        "crate_version": env!("CARGO_PKG_VERSION"),
        "rng": crate::output::manifest::RNG_DESCRIPTION,
    });
    super::std_types::StdString { data: json.to_string() }
}

/// The layout message of an experiment (`rows` as written in its config).
pub fn layout(exp: &Experiment, rows: &[String], stamp: Time) -> MazeLayout {
    let g = &exp.maze.grid;
    MazeLayout {
        stamp,
        experiment: exp.name.clone(),
        n_rows: g.n_rows() as u32,
        n_cols: g.n_cols() as u32,
        rows: rows.to_vec(),
        red_goal: exp.maze.red.number() as u16,
        blue_goal: exp.maze.blue.number() as u16,
        corridor: exp.maze.corridor.iter().map(|c| c.number() as u16).collect(),
        agent_names: Seat::BOTH.iter().map(|s| s.name().to_string()).collect(),
        agent_starts: exp.agents.iter().map(|a| a.start.number() as u16).collect(),
    }
}

/// An agent's action message for its step record.
pub fn action(seat: Seat, (run, trial): (usize, usize), s: &StepRecord, stamp: Time) -> AgentAction {
    let joint = JointAction::from_index(s.action).unwrap_or(JointAction::WAIT);
    AgentAction {
        stamp,
        agent: seat.name().to_string(),
        run: run as u32,
        trial: trial as u32,
        step: s.t as u32 + 1,
        r#move: joint.own.index() as u8 + 1,
        predicted_other_move: joint.other.index() as u8 + 1,
    }
}

/// An agent's diagnostics for its step record; `ids` maps plan indices to plan numbers.
pub fn diagnostics(
    seat: Seat,
    (run, trial): (usize, usize),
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
        run: run as u32,
        trial: trial as u32,
        step: s.t as u32 + 1,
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
pub fn world_state(run: usize, rec: &TrialRecord, t: usize, stamp: Time) -> WorldState {
    let steps = &rec.play.steps;
    WorldState {
        stamp,
        run: run as u32,
        trial: rec.trial as u32,
        step: t as u32 + 1,
        cells: steps.iter().map(|s| s[t].state[factor::OWN] as u16 + 1).collect(),
        observed_cells: steps.iter().map(|s| s[t].observations[0] as u16 + 1).collect(),
        last_moves: steps
            .iter()
            .map(|s| {
                if t == 0 {
                    0
                } else {
                    JointAction::from_index(s[t - 1].action).map_or(0, |j| j.own.index() as u8 + 1)
                }
            })
            .collect(),
    }
}

/// The outcome message of an offline trial.
pub fn outcome(run: usize, rec: &TrialRecord, stamp: Time) -> TrialOutcome {
    TrialOutcome {
        stamp,
        run: run as u32,
        trial: rec.trial as u32,
        outcome: rec.play.outcome.name().to_string(),
        steps: rec.play.t_end as u32,
        final_cells: rec.play.final_positions.iter().map(|c| c.number() as u16).collect(),
        reason: String::new(),
    }
}
