//! The salience model (MODEL.md §3, paper Eq. 5): geometric salience ξ, belief attenuation ξ̃,
//! sharpening ξ̂, position certainty `val` and the joint-goal cue κ.

use super::grid::{Cell, Grid};
use super::roles::{Context, Goal, N_CONTEXTS};
use serde::{Deserialize, Serialize};

/// A salience pair `(ξB, ξR)`.
pub type Pair = [f64; 2];

/// Which own-position salience the cue κ uses (MODEL.md §4.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CueOwnSalience {
    /// The code: sharpened ξ̂(s) except for the first other-position column, which uses ξ̃(s).
    #[default]
    CodeQuirk,
    /// The paper's plain product ξ̃(s)·ξ̃(s').
    Unsharpened,
}

/// Every salience table of one model build, kept for diagnostics and tests (fixture field
/// `salience`).
#[derive(Debug, Clone, PartialEq)]
pub struct SalienceTables {
    /// Belief component `m` that attenuates the salience.
    pub m: f64,
    /// Geometric salience ξ(s).
    pub xi: Vec<Pair>,
    /// Attenuated ξ̃(s).
    pub xi_att: Vec<Pair>,
    /// Three times sharpened ξ̂(s).
    pub xi_sharp: Vec<Pair>,
    /// `val[s][s']`, certainty of the other's position.
    pub val: Vec<Vec<f64>>,
    /// `kappa[c][s][s']`, raw cue probability of context `c`.
    pub kappa: Vec<Vec<Vec<f64>>>,
}

/// ξ(s) = (dR/(dR+dB), dB/(dR+dB)), computed as the code does via k = dB/dR.
pub fn geometric(grid: &Grid, cell: Cell, red: Cell, blue: Cell) -> Pair {
    let d_red = grid.distance(cell, red);
    if d_red == 0.0 {
        return [0.0, 1.0];
    }
    let k = grid.distance(cell, blue) / d_red;
    [1.0 / (1.0 + k), k / (1.0 + k)]
}

/// Belief attenuation (MODEL.md §3.2): only the larger component is scaled by `1 − (m − 0.5)`,
/// floored at 0.5, and the other set to its complement; no change for `m ≤ 0.5`.
pub fn attenuate(xi: Pair, m: f64) -> Pair {
    let mut x = xi;
    let i = if x[1] > x[0] { 1 } else { 0 };
    if m > 0.5 {
        x[i] *= 1.0 - (m - 0.5);
        if x[i] < 0.5 {
            x[i] = 0.5;
        }
        x[1 - i] = 1.0 - x[i];
    }
    x
}

/// `sh(x) = normalise(x ⊙ exp(x − 1/2))` ("split_salience").
pub fn sharpen(x: Pair) -> Pair {
    let y = [x[0] * (x[0] - 0.5).exp(), x[1] * (x[1] - 0.5).exp()];
    let z = y[0] + y[1];
    [y[0] / z, y[1] / z]
}

/// `val = 1 / (1 + 4 exp(−10 |(ξ̂R(s) − ξ̂B(s)) (ξ̂R(s') − ξ̂B(s'))|))` (MODEL.md §3.4).
pub fn certainty(own: Pair, other: Pair) -> f64 {
    let x = ((own[1] - own[0]) * (other[1] - other[0])).abs();
    1.0 / (1.0 + 4.0 * (-10.0 * x).exp())
}

/// The belief component that attenuates the map: `d2[BB]` for a blue goal, `d2[RR]` for red.
pub fn attenuating_mass(build_belief: &[f64], goal: Goal) -> f64 {
    build_belief[goal.shared_context().index()]
}

/// Builds every table for one agent from its build-time belief and its (sampled) goal.
pub fn tables(
    grid: &Grid,
    red: Cell,
    blue: Cell,
    build_belief: &[f64],
    goal: Goal,
    cue: CueOwnSalience,
) -> SalienceTables {
    let m = attenuating_mass(build_belief, goal);
    let xi: Vec<Pair> = grid.cells().map(|c| geometric(grid, c, red, blue)).collect();
    let xi_att: Vec<Pair> = xi.iter().map(|&x| attenuate(x, m)).collect();
    let xi_sharp: Vec<Pair> = xi_att.iter().map(|&x| sharpen(sharpen(sharpen(x)))).collect();
    let n = xi.len();
    let val = (0..n).map(|s| (0..n).map(|o| certainty(xi_sharp[s], xi_sharp[o])).collect()).collect();
    let kappa = Context::ALL
        .iter()
        .map(|ctx| {
            let (own_goal, other_goal) = ctx.goals();
            (0..n)
                .map(|s| {
                    (0..n)
                        .map(|o| {
                            let own = match cue {
                                CueOwnSalience::CodeQuirk if o != 0 => xi_sharp[s],
                                _ => xi_att[s],
                            };
                            own[own_goal.index()] * xi_att[o][other_goal.index()]
                        })
                        .collect()
                })
                .collect()
        })
        .collect();
    debug_assert_eq!(N_CONTEXTS, 4);
    SalienceTables { m, xi, xi_att, xi_sharp, val, kappa }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper() -> (Grid, Cell, Cell) {
        let g = Grid::paper();
        let (r, b) = (g.cell(10).unwrap(), g.cell(12).unwrap());
        (g, r, b)
    }

    #[test]
    fn geometric_salience_matches_model_md_table() {
        let (g, r, b) = paper();
        let xi = |n| geometric(&g, g.cell(n).unwrap(), r, b);
        assert!((xi(1)[0] - 0.3828).abs() < 1e-4);
        assert!((xi(9)[0] - 0.25).abs() < 1e-12);
        assert_eq!(xi(10), [0.0, 1.0]);
        assert_eq!(xi(12), [1.0, 0.0]);
        assert_eq!(xi(11), [0.5, 0.5]);
        assert!((xi(8)[0] - 0.6910).abs() < 1e-4);
    }

    #[test]
    fn attenuation_examples_of_model_md() {
        let (g, r, b) = paper();
        let xi = |n| geometric(&g, g.cell(n).unwrap(), r, b);
        let a9 = attenuate(xi(9), 0.7);
        assert!((a9[0] - 0.4).abs() < 1e-12 && (a9[1] - 0.6).abs() < 1e-12);
        let a10 = attenuate(xi(10), 0.7);
        assert!((a10[1] - 0.8).abs() < 1e-12);
        assert_eq!(attenuate(xi(1), 0.7), [0.5, 0.5]);
        assert_eq!(attenuate(xi(9), 0.5), xi(9));
    }

    #[test]
    fn certainty_and_cue_reference_values() {
        let (g, r, b) = paper();
        let t = tables(&g, r, b, &[0.5, 0.0, 0.0, 0.5], Goal::Blue, CueOwnSalience::CodeQuirk);
        let v = |a: usize, b: usize| t.val[a - 1][b - 1];
        assert!((v(9, 9) - 0.9990).abs() < 1e-4);
        assert!((v(1, 1) - 0.9420).abs() < 1e-4);
        assert!((v(10, 10) - 0.99982).abs() < 1e-5);
        assert!((v(14, 1) - 0.9823).abs() < 1e-4);
        assert!((v(11, 5) - 0.2).abs() < 1e-12);
        // κ_4(L9, L10) = ξ̂R(L9) · 1 and κ_1(L12, L1) = ξ̃B(L12) · ξ̃B(L1) (MODEL.md §4.3).
        assert!((t.kappa[3][8][9] - 0.9558).abs() < 1e-4);
        assert!((t.kappa[0][11][0] - 0.3828).abs() < 1e-4);
        assert!((t.kappa[0][11][11] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn attenuated_cue_values_of_model_md_13_3() {
        let (g, r, b) = paper();
        for (m, k1212, k121) in [(0.7, 0.7792, 0.4000), (0.9, 0.4736, 0.3000)] {
            let t = tables(&g, r, b, &[m, 0.0, 0.0, 1.0 - m], Goal::Blue, CueOwnSalience::CodeQuirk);
            assert!((t.kappa[0][11][11] - k1212).abs() < 1e-4, "m={m}");
            assert!((t.kappa[0][11][0] - k121).abs() < 1e-4, "m={m}");
        }
    }
}
