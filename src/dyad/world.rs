//! The world of the lock-step protocol within one trial: authoritative positions and the
//! seats' own-position observations (decision 0010), for any number of seats. Both
//! distributions are model-independent: B1 moves with the p0 leak, A1 is the identity with
//! the p0 leak (MODEL.md §4.1, §5.1).

use super::draws::DrawSource;
use crate::engine::{Likelihood, MoveTransition, Transition};
use crate::error::SimError;
use crate::maze::likelihoods::OwnPosition;
use crate::maze::{Cell, Goal, Maze, Move, Seat};

/// Positions of every seat within a trial, in seat order.
#[derive(Debug)]
pub struct World {
    moves: MoveTransition,
    observation: OwnPosition,
    cells: Vec<Cell>,
    observed: Vec<Cell>,
    last_moves: Vec<Option<Move>>,
}

impl World {
    /// Every seat at its start; the first observations are the cells themselves (the
    /// reference never reads o(1)).
    pub fn new(maze: &Maze, starts: &[Cell]) -> Self {
        let dest: Vec<Vec<usize>> =
            Move::ALL.iter().map(|&m| maze.grid.cells().map(|c| maze.grid.step(c, m).index()).collect()).collect();
        Self {
            moves: MoveTransition::new(maze.grid.n_cells(), &dest),
            observation: OwnPosition::new(maze.grid.n_cells()),
            cells: starts.to_vec(),
            observed: starts.to_vec(),
            last_moves: vec![None; starts.len()],
        }
    }

    /// Cells, in seat order.
    pub fn cells(&self) -> &[Cell] {
        &self.cells
    }

    /// Own-position observations, in seat order.
    pub fn observed(&self) -> &[Cell] {
        &self.observed
    }

    /// The moves executed last, in seat order (`None` before the first).
    pub fn last_moves(&self) -> &[Option<Move>] {
        &self.last_moves
    }

    /// Applies the moves of step `t` (one per seat of `seats`): each seat's next cell and its
    /// observation, drawn in seat order.
    pub fn advance(
        &mut self,
        t: usize,
        seats: &[Seat],
        moves: &[Move],
        draws: &mut dyn DrawSource,
    ) -> Result<(), SimError> {
        let mut col = vec![0.0; self.observation.n_outcomes()];
        for (i, (&seat, &mv)) in seats.iter().zip(moves).enumerate() {
            self.moves.column(mv.index(), self.cells[i].index(), &mut col);
            self.cells[i] = Cell::from_index(draws.state(seat, t, 0, &col)?);
            self.observation.column(&[self.cells[i].index(), 0, 0], &mut col);
            self.observed[i] = Cell::from_index(draws.observation(seat, t, 0, &col)?);
            self.last_moves[i] = Some(mv);
        }
        Ok(())
    }

    /// Every seat stands on a goal (the trial ends, MODEL.md §8).
    pub fn all_on_goals(&self, maze: &Maze) -> bool {
        self.cells.iter().all(|&c| maze.goal_at(c).is_some())
    }

    /// The goal every seat stands on, if they all stand on the same one.
    pub fn joint_goal(&self, maze: &Maze) -> Option<Goal> {
        let first = *self.cells.first()?;
        self.cells.iter().all(|&c| c == first).then(|| maze.goal_at(first)).flatten()
    }
}
