//! `steps.jsonl`: every step of every agent, one JSON object per line, policies in their
//! original numbering, cells, actions and steps 1-based.

use crate::dyad::TrialRecord;
use crate::engine::PolicyTable;
use crate::maze::{JointAction, Move, Seat};
use serde::Serialize;

#[derive(Serialize)]
struct StepLine<'a> {
    run: usize,
    trial: usize,
    agent: &'static str,
    t: usize,
    state: [usize; 3],
    observations: [usize; 4],
    belief_own: &'a [f64],
    belief_context: &'a [f64],
    belief_other: &'a [f64],
    allowed: Vec<u16>,
    g: Vec<f64>,
    risk: Vec<f64>,
    ambiguity: Vec<f64>,
    pi: &'a [f64],
    precision: f64,
    action_marginal: &'a [f64],
    action: usize,
    own_move: &'static str,
    predicted_other_move: &'static str,
}

fn move_name(m: Move) -> &'static str {
    match m {
        Move::Up => "up",
        Move::Down => "down",
        Move::Left => "left",
        Move::Right => "right",
        Move::Wait => "wait",
    }
}

/// The lines of one run's trials (each ends with a newline).
/// `tables[i]` is the policy table of seat `i`.
pub fn lines(run: usize, records: &[TrialRecord], tables: &[PolicyTable]) -> Result<String, serde_json::Error> {
    let mut out = String::new();
    for rec in records {
        for ((seat, steps), table) in Seat::BOTH.iter().zip(&rec.play.steps).zip(tables) {
            for s in steps {
                let d = &s.decision;
                let joint = JointAction::from_index(s.action).unwrap_or(JointAction::WAIT);
                let line = StepLine {
                    run,
                    trial: rec.trial,
                    agent: seat.name(),
                    t: s.t + 1,
                    state: s.state.map(|x| x + 1),
                    observations: s.observations.map(|x| x + 1),
                    belief_own: &d.posterior[0],
                    belief_context: &d.posterior[1],
                    belief_other: &d.posterior[2],
                    allowed: d.allowed.iter().map(|&k| table.id(k)).collect(),
                    g: d.values.iter().map(|v| v.g).collect(),
                    risk: d.values.iter().map(|v| v.risk).collect(),
                    ambiguity: d.values.iter().map(|v| v.ambiguity).collect(),
                    pi: &d.pi,
                    precision: d.precision,
                    action_marginal: &d.action_marginal,
                    action: s.action + 1,
                    own_move: move_name(joint.own),
                    predicted_other_move: move_name(joint.other),
                };
                out.push_str(&serde_json::to_string(&line)?);
                out.push('\n');
            }
        }
    }
    Ok(out)
}
