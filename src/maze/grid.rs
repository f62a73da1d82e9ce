//! Maze geometry (MODEL.md §1): open cells numbered column-major, moves, Euclidean distances.

use serde::{Deserialize, Serialize};
use std::fmt;

/// A location: index of an open cell in column-major order, 0-based inside the crate and
/// displayed 1-based as in the paper (`L1`..`L21`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Cell(u16);

impl Cell {
    /// From a 0-based index (unchecked against a grid; use [`Grid::cell`] for user input).
    pub const fn from_index(i: usize) -> Self {
        Cell(i as u16)
    }
    /// 0-based index.
    pub const fn index(self) -> usize {
        self.0 as usize
    }
    /// 1-based number, as in the paper.
    pub const fn number(self) -> usize {
        self.0 as usize + 1
    }
}

impl fmt::Display for Cell {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "L{}", self.number())
    }
}

/// A single agent's move (MODEL.md §1.2), in the reference's order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Move {
    /// Row − 1.
    Up,
    /// Row + 1.
    Down,
    /// Column − 1.
    Left,
    /// Column + 1.
    Right,
    /// Stay.
    Wait,
}

impl Move {
    /// All moves in index order.
    pub const ALL: [Move; 5] = [Move::Up, Move::Down, Move::Left, Move::Right, Move::Wait];

    /// 0-based index (`up` = 0 … `wait` = 4).
    pub const fn index(self) -> usize {
        self as usize
    }

    /// From a 0-based index.
    pub fn from_index(i: usize) -> Option<Self> {
        Self::ALL.get(i).copied()
    }

    /// From the letters used in MODEL.md §6.1 (U, D, L, R, W).
    pub fn from_letter(c: char) -> Option<Self> {
        match c {
            'U' => Some(Move::Up),
            'D' => Some(Move::Down),
            'L' => Some(Move::Left),
            'R' => Some(Move::Right),
            'W' => Some(Move::Wait),
            _ => None,
        }
    }

    /// Lower-case name, as the participant page and `responses.csv` write it.
    pub const fn name(self) -> &'static str {
        match self {
            Move::Up => "up",
            Move::Down => "down",
            Move::Left => "left",
            Move::Right => "right",
            Move::Wait => "wait",
        }
    }

    /// From its [`Move::name`].
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }

    fn delta(self) -> (i32, i32) {
        match self {
            Move::Up => (-1, 0),
            Move::Down => (1, 0),
            Move::Left => (0, -1),
            Move::Right => (0, 1),
            Move::Wait => (0, 0),
        }
    }
}

/// Number of single-agent moves.
pub const N_MOVES: usize = 5;

/// A rectangular grid of open cells and walls.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    n_rows: usize,
    n_cols: usize,
    /// (row, col), 0-based, of every open cell in column-major order.
    coords: Vec<(usize, usize)>,
    /// `lookup[r * n_cols + c]` = cell index of an open cell.
    lookup: Vec<Option<Cell>>,
}

/// The paper's 5×5 maze with four wall cells.
pub const PAPER_ROWS: [&str; 5] = [".....", ".#.#.", ".....", ".#.#.", "....."];

impl Grid {
    /// Parses rows of `.` (open) and `#` (wall), all of the same length.
    pub fn from_rows<S: AsRef<str>>(rows: &[S]) -> Result<Self, String> {
        let n_rows = rows.len();
        let n_cols = rows.first().map_or(0, |r| r.as_ref().chars().count());
        if n_rows == 0 || n_cols == 0 {
            return Err("the grid needs at least one row and one column".into());
        }
        let mut open = vec![false; n_rows * n_cols];
        for (r, row) in rows.iter().enumerate() {
            let row = row.as_ref();
            if row.chars().count() != n_cols {
                return Err(format!("row {} has {} cells, expected {n_cols}", r + 1, row.chars().count()));
            }
            for (c, ch) in row.chars().enumerate() {
                open[r * n_cols + c] = match ch {
                    '.' => true,
                    '#' => false,
                    other => return Err(format!("row {} has '{other}', expected '.' or '#'", r + 1)),
                };
            }
        }
        let n_open = open.iter().filter(|&&o| o).count();
        if n_open < 2 {
            return Err("the grid needs at least two open cells".into());
        }
        if n_open > usize::from(u16::MAX) {
            return Err("the grid has too many open cells".into());
        }
        Ok(Self::from_mask(n_rows, n_cols, &open))
    }

    /// Numbers the open cells of a row-major mask column-major.
    fn from_mask(n_rows: usize, n_cols: usize, open: &[bool]) -> Self {
        let mut coords = Vec::new();
        let mut lookup = vec![None; n_rows * n_cols];
        for c in 0..n_cols {
            for r in 0..n_rows {
                if open[r * n_cols + c] {
                    lookup[r * n_cols + c] = Some(Cell::from_index(coords.len()));
                    coords.push((r, c));
                }
            }
        }
        Self { n_rows, n_cols, coords, lookup }
    }

    /// The paper's maze (MODEL.md §1.1).
    pub fn paper() -> Self {
        let open: Vec<bool> = PAPER_ROWS.iter().flat_map(|row| row.chars().map(|ch| ch == '.')).collect();
        Self::from_mask(PAPER_ROWS.len(), PAPER_ROWS[0].len(), &open)
    }

    /// Number of open cells (locations).
    pub fn n_cells(&self) -> usize {
        self.coords.len()
    }

    /// Grid height.
    pub fn n_rows(&self) -> usize {
        self.n_rows
    }

    /// Grid width.
    pub fn n_cols(&self) -> usize {
        self.n_cols
    }

    /// The cell with 1-based number `number`, if it exists.
    pub fn cell(&self, number: usize) -> Option<Cell> {
        (1..=self.n_cells()).contains(&number).then(|| Cell::from_index(number - 1))
    }

    /// The rows as written in configs and `MazeLayout`: `.` open, `#` wall.
    pub fn rows(&self) -> Vec<String> {
        (0..self.n_rows)
            .map(|r| {
                (0..self.n_cols).map(|c| if self.lookup[r * self.n_cols + c].is_some() { '.' } else { '#' }).collect()
            })
            .collect()
    }

    /// Every cell in numbering order.
    pub fn cells(&self) -> impl Iterator<Item = Cell> {
        (0..self.n_cells()).map(Cell::from_index)
    }

    /// 0-based (row, column).
    pub fn coords(&self, cell: Cell) -> (usize, usize) {
        self.coords[cell.index()]
    }

    /// Where `mv` leads from `cell`: walls and edges leave the agent in place.
    pub fn step(&self, cell: Cell, mv: Move) -> Cell {
        let (r, c) = self.coords(cell);
        let (dr, dc) = mv.delta();
        let (nr, nc) = (r as i64 + i64::from(dr), c as i64 + i64::from(dc));
        if nr < 0 || nc < 0 || nr >= self.n_rows as i64 || nc >= self.n_cols as i64 {
            return cell;
        }
        self.lookup[nr as usize * self.n_cols + nc as usize].unwrap_or(cell)
    }

    /// Euclidean distance between two cells' grid coordinates (MODEL.md §1.4).
    pub fn distance(&self, a: Cell, b: Cell) -> f64 {
        let (ra, ca) = self.coords(a);
        let (rb, cb) = self.coords(b);
        let (dr, dc) = (ra as f64 - rb as f64, ca as f64 - cb as f64);
        (dr * dr + dc * dc).sqrt()
    }

    /// Destination table `dest[move][cell]`.
    pub fn move_table(&self) -> Vec<Vec<Cell>> {
        Move::ALL.iter().map(|&m| self.cells().map(|c| self.step(c, m)).collect()).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_grid_matches_model_md_numbering_and_moves() {
        let g = Grid::paper();
        assert_eq!(g.n_cells(), 21);
        let l = |n| g.cell(n).unwrap();
        assert_eq!(g.coords(l(10)), (1, 2));
        assert_eq!(g.coords(l(12)), (3, 2));
        assert_eq!(g.coords(l(19)), (2, 4));
        // A few rows of the destination table of MODEL.md §1.2.
        assert_eq!(g.step(l(1), Move::Down), l(2));
        assert_eq!(g.step(l(2), Move::Right), l(2));
        assert_eq!(g.step(l(9), Move::Down), l(10));
        assert_eq!(g.step(l(11), Move::Left), l(7));
        assert_eq!(g.step(l(19), Move::Up), l(18));
        assert_eq!(g.step(l(21), Move::Left), l(16));
        assert_eq!(g.step(l(21), Move::Right), l(21));
    }

    #[test]
    fn bad_rows_are_rejected_with_the_reason() {
        assert!(Grid::from_rows(&["..", "."]).unwrap_err().contains("row 2"));
        assert!(Grid::from_rows(&[".x"]).unwrap_err().contains("'x'"));
    }
}
