//! The world of the lock-step protocol: authoritative positions and the agents' own-position
//! observations (decision 0010). Both distributions are model-independent: B1 moves with the
//! p0 leak, A1 is the identity with the p0 leak (MODEL.md §4.1, §5.1).

use super::draws::DrawSource;
use crate::engine::{Likelihood, MoveTransition, Transition};
use crate::error::SimError;
use crate::maze::likelihoods::OwnPosition;
use crate::maze::{Cell, Maze, Move, Seat};

/// Positions of both agents within a trial.
#[derive(Debug)]
pub struct World<'a> {
    maze: &'a Maze,
    moves: MoveTransition,
    observation: OwnPosition,
    cells: [usize; 2],
    observed: [usize; 2],
    last_moves: [Option<Move>; 2],
}

impl<'a> World<'a> {
    /// Both agents at their starts; the first observations are the cells themselves (the
    /// reference never reads o(1)).
    pub fn new(maze: &'a Maze, starts: [Cell; 2]) -> Self {
        let dest: Vec<Vec<usize>> =
            Move::ALL.iter().map(|&m| maze.grid.cells().map(|c| maze.grid.step(c, m).index()).collect()).collect();
        let cells = starts.map(Cell::index);
        Self {
            maze,
            moves: MoveTransition::new(maze.grid.n_cells(), &dest),
            observation: OwnPosition::new(maze.grid.n_cells()),
            cells,
            observed: cells,
            last_moves: [None, None],
        }
    }

    /// Cell of `seat`.
    pub fn cell(&self, seat: Seat) -> usize {
        self.cells[seat.index()]
    }

    /// Own-position observation of `seat`.
    pub fn observed(&self, seat: Seat) -> usize {
        self.observed[seat.index()]
    }

    /// The move `seat` executed last.
    pub fn last_move(&self, seat: Seat) -> Option<Move> {
        self.last_moves[seat.index()]
    }

    /// Applies both moves of step `t`: each agent's next cell and its observation, in seat order.
    pub fn advance(&mut self, t: usize, moves: [Move; 2], draws: &mut dyn DrawSource) -> Result<(), SimError> {
        let n = self.maze.grid.n_cells();
        let mut col = vec![0.0; n];
        for seat in Seat::BOTH {
            let i = seat.index();
            self.moves.column(moves[i].index(), self.cells[i], &mut col);
            self.cells[i] = draws.state(seat, t, 0, &col)?;
            self.observation.column(&[self.cells[i], 0, 0], &mut col);
            self.observed[i] = draws.observation(seat, t, 0, &col)?;
            self.last_moves[i] = Some(moves[i]);
        }
        Ok(())
    }

    /// Both agents stand on a goal (the trial ends, MODEL.md §8).
    pub fn both_on_goals(&self) -> bool {
        self.cells.iter().all(|&c| self.maze.goal_at(Cell::from_index(c)).is_some())
    }
}
