//! The dyad's plan library (MODEL.md §6.1): the paper's 25 joint plans, or plans from config,
//! and the authors' strategy classes.

use super::grid::{Cell, Grid, Move};
use super::roles::{JointAction, Seat};
use crate::engine::PolicyTable;
use crate::error::ModelError;

/// One joint plan of the dyad: both agents' move sequences (identity based, not own/other).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DyadPlan {
    /// Stable number (the paper's original policy number for the built-in library).
    pub id: u16,
    /// White agent's moves, one per step.
    pub white: Vec<Move>,
    /// Grey agent's moves, one per step.
    pub grey: Vec<Move>,
}

impl DyadPlan {
    /// The moves of `seat`.
    pub fn moves(&self, seat: Seat) -> &[Move] {
        match seat {
            Seat::White => &self.white,
            Seat::Grey => &self.grey,
        }
    }

    /// Joint action at step `t` from `seat`'s point of view.
    pub fn joint(&self, seat: Seat, t: usize) -> JointAction {
        JointAction { own: self.moves(seat)[t], other: self.moves(seat.other())[t] }
    }
}

/// The columns of the code's `V1` (agent 1's joint actions, 1-based), MODEL.md §6.1.
const PAPER_V1: [[u8; 9]; 25] = [
    [1, 1, 14, 14, 7, 25, 25, 25, 25],
    [7, 7, 14, 14, 1, 25, 25, 25, 25],
    [11, 11, 4, 24, 22, 25, 25, 25, 25],
    [12, 12, 9, 24, 21, 25, 25, 25, 25],
    [14, 14, 1, 25, 25, 25, 25, 25, 25],
    [14, 14, 2, 25, 25, 25, 25, 25, 25],
    [14, 14, 6, 25, 25, 25, 25, 25, 25],
    [14, 14, 7, 25, 25, 25, 25, 25, 25],
    [22, 22, 14, 14, 6, 25, 25, 25, 25],
    [12, 12, 24, 24, 6, 25, 25, 25, 25],
    [9, 9, 15, 15, 2, 25, 25, 25, 25],
    [10, 10, 14, 14, 2, 25, 25, 25, 25],
    [21, 21, 14, 14, 2, 25, 25, 25, 25],
    [11, 11, 24, 24, 2, 25, 25, 25, 25],
    [4, 4, 15, 15, 6, 25, 25, 25, 25],
    [5, 5, 14, 14, 6, 25, 25, 25, 25],
    [6, 6, 14, 14, 2, 25, 25, 25, 25],
    [2, 2, 14, 14, 6, 25, 25, 25, 25],
    [12, 12, 24, 24, 1, 25, 25, 25, 25],
    [11, 11, 24, 24, 7, 25, 25, 25, 25],
    [4, 4, 11, 15, 10, 25, 25, 25, 25],
    [9, 9, 12, 15, 5, 25, 25, 25, 25],
    [9, 9, 15, 15, 1, 25, 25, 25, 25],
    [4, 4, 15, 15, 7, 25, 25, 25, 25],
    [25, 25, 25, 25, 25, 25, 25, 25, 25],
];

/// The paper's 25 plans with horizon 9, numbered 1-25 as in MODEL.md §6.1.
pub fn paper_plans() -> Vec<DyadPlan> {
    PAPER_V1
        .iter()
        .enumerate()
        .map(|(k, col)| {
            let joint: Vec<JointAction> =
                col.iter().map(|&u| JointAction::from_index(usize::from(u) - 1).unwrap_or(JointAction::WAIT)).collect();
            DyadPlan {
                id: k as u16 + 1,
                white: joint.iter().map(|j| j.own).collect(),
                grey: joint.iter().map(|j| j.other).collect(),
            }
        })
        .collect()
}

/// Parses a plan written as `WHITE/GREY` move letters (e.g. `UULLD/UURRD`), padded with waits
/// to `horizon`.
pub fn parse_plan(id: u16, text: &str, horizon: usize) -> Result<DyadPlan, String> {
    let (w, g) = text.split_once('/').ok_or_else(|| format!("plan {text:?}: expected WHITE/GREY"))?;
    let parse = |s: &str| -> Result<Vec<Move>, String> {
        let moves = s
            .chars()
            .map(|c| Move::from_letter(c).ok_or_else(|| format!("plan {text:?}: unknown move '{c}'")))
            .collect::<Result<Vec<_>, _>>()?;
        if moves.len() != horizon {
            return Err(format!(
                "plan {text:?}: {s:?} has {} moves; each side needs one per step of the horizon ({horizon}, W to wait)",
                moves.len()
            ));
        }
        Ok(moves)
    };
    Ok(DyadPlan { id, white: parse(w)?, grey: parse(g)? })
}

/// The engine's policy table for `seat` (own move first in every joint action).
pub fn policy_table(plans: &[DyadPlan], seat: Seat) -> Result<PolicyTable, ModelError> {
    let actions = plans.iter().map(|p| (0..p.white.len()).map(|t| p.joint(seat, t).index()).collect()).collect();
    PolicyTable::new(actions, plans.iter().map(|p| p.id).collect(), super::roles::N_JOINT)
}

/// The authors' strategy class of a plan for one agent (`P_INDEX`, MODEL.md §6.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PlanClass {
    /// Perimeter path avoiding the corridor ("social epistemic").
    Long,
    /// Through the corridor without waiting ("pragmatic").
    Short,
    /// Waits first, then through the corridor.
    WaitsThenMiddle,
    /// Through the corridor with waits in between.
    MiddleThenWaits,
    /// Never moves.
    Waits,
}

/// Classifies `moves` from `start` against the corridor cells.
pub fn plan_class(grid: &Grid, start: Cell, moves: &[Move], corridor: &[Cell]) -> PlanClass {
    let last_move = moves.iter().rposition(|&m| m != Move::Wait);
    let Some(last_move) = last_move else { return PlanClass::Waits };
    let mut cell = start;
    let mut visits_corridor = corridor.contains(&cell);
    for &m in moves {
        cell = grid.step(cell, m);
        visits_corridor |= corridor.contains(&cell);
    }
    if !visits_corridor {
        return PlanClass::Long;
    }
    let first_move = moves.iter().position(|&m| m != Move::Wait).unwrap_or(0);
    if first_move > 0 {
        PlanClass::WaitsThenMiddle
    } else if moves[..last_move].contains(&Move::Wait) {
        PlanClass::MiddleThenWaits
    } else {
        PlanClass::Short
    }
}

/// The plan library an agent plans with. The reference uses the plans as given. The
/// receding-horizon variant adds every plan delayed by 1..T−1 steps (waits in front, the end cut
/// at the horizon), so that at any step every tail of every plan can be chosen from the current
/// belief (decision 0012). A delayed copy of plan `id` by `d` steps gets id `id + 1000·d`.
pub fn planning_library(plans: &[DyadPlan], receding: bool) -> Vec<DyadPlan> {
    let mut out: Vec<DyadPlan> = plans.to_vec();
    if !receding {
        return out;
    }
    let horizon = plans.first().map_or(0, |p| p.white.len());
    for delay in 1..horizon {
        for p in plans {
            let shift = |m: &[Move]| {
                let mut v = vec![Move::Wait; delay];
                v.extend_from_slice(&m[..horizon - delay]);
                v
            };
            let q = DyadPlan { id: p.id + 1000 * delay as u16, white: shift(&p.white), grey: shift(&p.grey) };
            if !out.iter().any(|o| o.white == q.white && o.grey == q.grey) {
                out.push(q);
            }
        }
    }
    out
}
