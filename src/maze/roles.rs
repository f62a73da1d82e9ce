//! Seats, goals, roles, joint-goal contexts and joint actions of the dyad (MODEL.md §1.3, §2).

use super::grid::{Move, N_MOVES};
use serde::{Deserialize, Serialize};
use std::fmt;

/// Which agent of the dyad.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Seat {
    /// Agent 1, the white agent (the leader in Sim 2).
    White,
    /// Agent 2, the grey agent.
    Grey,
}

impl Seat {
    /// Both seats in agent order.
    pub const BOTH: [Seat; 2] = [Seat::White, Seat::Grey];
    /// 0-based agent index.
    pub const fn index(self) -> usize {
        match self {
            Seat::White => 0,
            Seat::Grey => 1,
        }
    }
    /// The partner.
    pub const fn other(self) -> Seat {
        match self {
            Seat::White => Seat::Grey,
            Seat::Grey => Seat::White,
        }
    }
    /// Lower-case name, as in topics, messages and outputs.
    pub const fn name(self) -> &'static str {
        match self {
            Seat::White => "white",
            Seat::Grey => "grey",
        }
    }
    /// The seat of a name (`white`, `grey`); `None` for anything else.
    pub fn from_name(name: &str) -> Option<Seat> {
        Seat::BOTH.into_iter().find(|s| s.name() == name)
    }
}

impl fmt::Display for Seat {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A button. The code calls blue "square" and red "circle".
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Goal {
    /// Blue button (L12 in the paper's maze).
    Blue,
    /// Red button (L10).
    Red,
}

impl Goal {
    /// Index into salience pairs `(ξB, ξR)`: blue 0, red 1.
    pub const fn index(self) -> usize {
        match self {
            Goal::Blue => 0,
            Goal::Red => 1,
        }
    }

    /// The context "both on this goal" (BB or RR).
    pub const fn shared_context(self) -> Context {
        match self {
            Goal::Blue => Context::BB,
            Goal::Red => Context::RR,
        }
    }

    /// Lower-case name, as written in outputs.
    pub const fn name(self) -> &'static str {
        match self {
            Goal::Blue => "blue",
            Goal::Red => "red",
        }
    }
}

impl fmt::Display for Goal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// An agent's role.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// Knows the joint goal and prefers it (C3 one-hot).
    Leader,
    /// Infers the joint goal from the partner (C3 = (0.5, 0, 0, 0.5)).
    Follower,
}

/// Agent-relative joint-goal context `(own goal, other's goal)` (MODEL.md §2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Context {
    /// Both blue.
    BB,
    /// Own blue, other red.
    BR,
    /// Own red, other blue.
    RB,
    /// Both red.
    RR,
}

/// Number of contexts.
pub const N_CONTEXTS: usize = 4;

impl Context {
    /// All contexts in index order.
    pub const ALL: [Context; 4] = [Context::BB, Context::BR, Context::RB, Context::RR];

    /// 0-based index.
    pub const fn index(self) -> usize {
        self as usize
    }

    /// (own goal, other's goal).
    pub const fn goals(self) -> (Goal, Goal) {
        match self {
            Context::BB => (Goal::Blue, Goal::Blue),
            Context::BR => (Goal::Blue, Goal::Red),
            Context::RB => (Goal::Red, Goal::Blue),
            Context::RR => (Goal::Red, Goal::Red),
        }
    }
}

/// Number of joint actions of a dyad.
pub const N_JOINT: usize = N_MOVES * N_MOVES;

/// A dyad's joint action from one agent's point of view: `u = 5·(own − 1) + other` in the
/// paper's 1-based numbering, `5·own + other` 0-based.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct JointAction {
    /// The agent's own move.
    pub own: Move,
    /// The (predicted or actual) move of the other.
    pub other: Move,
}

impl JointAction {
    /// Both wait (`u = 25`).
    pub const WAIT: JointAction = JointAction { own: Move::Wait, other: Move::Wait };

    /// 0-based index.
    pub const fn index(self) -> usize {
        self.own.index() * N_MOVES + self.other.index()
    }

    /// From a 0-based index; `None` when out of range.
    pub fn from_index(u: usize) -> Option<Self> {
        if u >= N_JOINT {
            return None;
        }
        Some(Self { own: Move::from_index(u / N_MOVES)?, other: Move::from_index(u % N_MOVES)? })
    }

    /// The same joint action seen by the other agent.
    pub const fn mirrored(self) -> Self {
        Self { own: self.other, other: self.own }
    }
}
