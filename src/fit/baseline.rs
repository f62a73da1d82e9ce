//! A model-free baseline for model comparison (issue 12 item 2): each move is a softmax over
//! how close it brings the seat to the nearer button, `p(m) ∝ exp(−κ · d(step(cell, m)))`
//! with `d` the shortest-path distance in the maze to the nearer of the two buttons and one
//! parameter, the inverse temperature κ, mixed with the same lapse as the model's
//! (`(1 − ε) p + ε/5`). It knows nothing of the partner, the goal or the trial's history.

use super::record::SeatRecord;
use crate::maze::{Cell, Grid, Maze, Move, N_MOVES};
use std::collections::VecDeque;

/// The baseline's search range of κ (log scale).
pub const KAPPA_RANGE: (f64, f64) = (0.01, 100.0);

/// The baseline fitted to one seat.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaselineFit {
    /// The maximum-likelihood κ on the grid.
    pub kappa: f64,
    /// The log-likelihood there.
    pub log_likelihood: f64,
    /// Moves scored.
    pub n_moves: usize,
}

/// Shortest-path distances of every cell to `goal` (moves between open cells).
fn distances(grid: &Grid, goal: Cell) -> Vec<usize> {
    let mut d = vec![usize::MAX; grid.n_cells()];
    d[goal.index()] = 0;
    let mut queue = VecDeque::from([goal]);
    while let Some(c) = queue.pop_front() {
        for m in Move::ALL {
            let next = grid.step(c, m);
            if d[next.index()] == usize::MAX {
                d[next.index()] = d[c.index()] + 1;
                queue.push_back(next);
            }
        }
    }
    d
}

/// Per scored move: the distances to the nearer button after each of the five moves, and
/// which move was made.
fn choices(record: &SeatRecord, maze: &Maze) -> Vec<([f64; N_MOVES], usize)> {
    let (red, blue) = (distances(&maze.grid, maze.red), distances(&maze.grid, maze.blue));
    let nearer = |c: Cell| red[c.index()].min(blue[c.index()]) as f64;
    let seat = record.seat.index();
    let mut out = Vec::with_capacity(record.n_moves());
    for t in &record.trials {
        for s in &t.states {
            let (Some(&m), Some(&cell)) = (t.moves.get(&s.key.step), s.cells.get(seat)) else { continue };
            let mut d = [0.0; N_MOVES];
            for (k, mv) in Move::ALL.into_iter().enumerate() {
                d[k] = nearer(maze.grid.step(cell, mv));
            }
            out.push((d, m.index()));
        }
    }
    out
}

fn log_likelihood(choices: &[([f64; N_MOVES], usize)], kappa: f64, lapse: f64) -> f64 {
    choices
        .iter()
        .map(|(d, m)| {
            let top = d.iter().fold(f64::INFINITY, |a, &b| a.min(b));
            let w: Vec<f64> = d.iter().map(|&x| (-kappa * (x - top)).exp()).collect();
            let p = w[*m] / w.iter().sum::<f64>();
            ((1.0 - lapse) * p + lapse / N_MOVES as f64).ln()
        })
        .sum()
}

/// Fits κ on a grid of 121 points (log scale) over [`KAPPA_RANGE`].
pub fn fit_baseline(record: &SeatRecord, maze: &Maze, lapse: f64) -> BaselineFit {
    let c = choices(record, maze);
    let (lo, hi) = (KAPPA_RANGE.0.ln(), KAPPA_RANGE.1.ln());
    let mut best = BaselineFit { kappa: KAPPA_RANGE.0, log_likelihood: f64::NEG_INFINITY, n_moves: c.len() };
    for i in 0..121 {
        let kappa = (lo + (hi - lo) * i as f64 / 120.0).exp();
        let ll = log_likelihood(&c, kappa, lapse);
        if ll > best.log_likelihood {
            best = BaselineFit { kappa, log_likelihood: ll, n_moves: c.len() };
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances_follow_the_corridors_and_a_greedy_walker_is_explained_by_a_large_kappa() {
        let maze = Maze::paper();
        let cell = |n: usize| maze.grid.cell(n).unwrap();
        let d = distances(&maze.grid, maze.red);
        assert_eq!(d[maze.red.index()], 0);
        assert!(d.iter().all(|&v| v != usize::MAX), "every cell reaches the button");
        // A move that brings the seat closer is the most likely one under κ > 0.
        let here = cell(19);
        let c = [(std::array::from_fn(|k| d[maze.grid.step(here, Move::ALL[k]).index()] as f64), 0usize)];
        let best = c[0].0.iter().cloned().fold(f64::INFINITY, f64::min);
        let greedy = c[0].0.iter().position(|&v| v == best).unwrap();
        let c = [(c[0].0, greedy)];
        assert!(log_likelihood(&c, 10.0, 0.0) > log_likelihood(&c, 0.01, 0.0));
        assert!((log_likelihood(&c, 0.0, 0.0) - (0.2f64).ln()).abs() < 1e-12, "κ = 0 is uniform");
    }
}
