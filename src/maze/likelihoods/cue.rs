//! A3, the joint-goal cue (MODEL.md §4.3): what an agent sees of the partner's heading, given
//! the context and both positions, from the salience tables of Eq. 5.

use super::{dot, dot_rows, ln_eps, risk_of, sum, Likelihood, Pair, Predicted, CTX, OTHER, OWN, P0};

/// A3: the joint-goal cue, a noisy identity over the contexts with hit probability κ_c(s, s')
/// (MODEL.md §4.3), or uniform in the no-interactive-inference control.
#[derive(Debug, Clone)]
pub struct JointGoalCue {
    n: usize,
    n_ctx: usize,
    uniform: bool,
    /// `kappa[(c * n + s) * n + s']`, raw.
    kappa: Vec<f64>,
    /// Normalised hit and miss entries and their logs, same layout.
    hit: Vec<f64>,
    miss: Vec<f64>,
    ln_hit: Vec<f64>,
    ln_miss: Vec<f64>,
    h: Vec<f64>,
    /// `1 / Z` with `Z = 1 + K·p0`.
    inv_z: f64,
    rank_one: Option<RankOne>,
}

/// κ_c(s, s') = main_g(s)·other_h(s') for s' ≠ first cell, first_g(s)·other_h(s') at the first
/// cell (MODEL.md §4.3), for context c = (g, h).
#[derive(Debug, Clone)]
struct RankOne {
    main: Vec<Pair>,
    first: Vec<Pair>,
    other: Vec<Pair>,
    goals: Vec<(usize, usize)>,
    /// The rows of `h` that differ bit for bit, in order of first occurrence, and the one
    /// each row of `h` equals (`h_row_of[i] <= i`): many cells share a salience, so 84 rows
    /// hold 27 distinct ones in the paper's maze, and equal rows give equal dots.
    h_distinct: Vec<f64>,
    h_row_of: Vec<usize>,
}

/// The distinct rows of a row-major table with rows of length `n` and, per row, the index of
/// the distinct row it equals bit for bit.
fn distinct_rows(table: &[f64], n: usize) -> (Vec<f64>, Vec<usize>) {
    let mut distinct: Vec<f64> = Vec::new();
    let mut row_of = Vec::new();
    for row in table.chunks_exact(n.max(1)) {
        let same = |d: &[f64]| d.iter().zip(row).all(|(a, b)| a.to_bits() == b.to_bits());
        let found = distinct.chunks_exact(n.max(1)).position(same);
        row_of.push(found.unwrap_or_else(|| {
            distinct.extend_from_slice(row);
            distinct.len() / n.max(1) - 1
        }));
    }
    (distinct, row_of)
}

impl JointGoalCue {
    /// From `kappa[c][s][s']`; `uniform` makes every column 1/K (raw A3 ≡ 0).
    pub fn new(kappa: &[Vec<Vec<f64>>], uniform: bool) -> Self {
        let n_ctx = kappa.len();
        let n = kappa.first().map_or(0, Vec::len);
        let k_minus_1 = n_ctx as f64 - 1.0;
        let mut flat = Vec::with_capacity(n_ctx * n * n);
        let (mut hit, mut miss, mut h) = (Vec::new(), Vec::new(), Vec::new());
        for table in kappa {
            for row in table {
                for &k in row {
                    let (k_raw, m_raw) = if uniform { (0.0, 0.0) } else { (k, (1.0 - k) / k_minus_1) };
                    let z = (k_raw + P0) + k_minus_1 * (m_raw + P0);
                    let (a, b) = ((k_raw + P0) / z, (m_raw + P0) / z);
                    flat.push(if uniform { 0.0 } else { k });
                    hit.push(a);
                    miss.push(b);
                    h.push(a * ln_eps(a) + k_minus_1 * b * ln_eps(b));
                }
            }
        }
        let ln_hit = hit.iter().map(|&v| ln_eps(v)).collect();
        let ln_miss = miss.iter().map(|&v| ln_eps(v)).collect();
        let inv_z = 1.0 / (1.0 + n_ctx as f64 * P0);
        Self { n, n_ctx, uniform, kappa: flat, hit, miss, ln_hit, ln_miss, h, inv_z, rank_one: None }
    }

    /// Declares the product structure of κ (own salience × other's salience per context, with
    /// the code's first-column quirk) so predictions need O(n) instead of O(n²) work for the
    /// hit probabilities. `goals[c]` is (own goal index, other's goal index) of context c.
    pub fn with_rank_one(
        mut self,
        main: Vec<Pair>,
        first: Vec<Pair>,
        other: Vec<Pair>,
        goals: Vec<(usize, usize)>,
    ) -> Self {
        if !self.uniform {
            let (h_distinct, h_row_of) = distinct_rows(&self.h, self.n);
            self.rank_one = Some(RankOne { main, first, other, goals, h_distinct, h_row_of });
        }
        self
    }

    fn index(&self, c: usize, s: usize, o: usize) -> usize {
        (c * self.n + s) * self.n + o
    }
}

impl Likelihood for JointGoalCue {
    fn n_outcomes(&self) -> usize {
        self.n_ctx
    }
    fn prob(&self, o: usize, s: &[usize]) -> f64 {
        let i = self.index(s[CTX], s[OWN], s[OTHER]);
        if o == s[CTX] {
            self.hit[i]
        } else {
            self.miss[i]
        }
    }
    fn ln_prob(&self, o: usize, s: &[usize]) -> f64 {
        let i = self.index(s[CTX], s[OWN], s[OTHER]);
        if o == s[CTX] {
            self.ln_hit[i]
        } else {
            self.ln_miss[i]
        }
    }
    fn predict(&self, x: &[&[f64]], q: &mut [f64]) -> f64 {
        let (own, ctx, other) = (x[OWN], x[CTX], x[OTHER]);
        let pos_mass = sum(own) * sum(other);
        if self.uniform {
            let ctx_mass: f64 = ctx.iter().sum();
            q.iter_mut().for_each(|v| *v = self.hit[0] * ctx_mass * pos_mass);
            return self.h[0] * ctx_mass * pos_mass;
        }
        let n = self.n;
        let k_minus_1 = self.n_ctx as f64 - 1.0;
        let mut base = 0.0;
        let mut ambiguity = 0.0;
        for (c, qc) in q.iter_mut().enumerate() {
            // E[κ_c] and E[H_c] under the position marginals.
            let mut expected_kappa = 0.0;
            let mut expected_h = 0.0;
            for (s, &w) in own.iter().enumerate() {
                let row = (c * n + s) * n..(c * n + s + 1) * n;
                expected_kappa += w * dot(&self.kappa[row.clone()], other);
                expected_h += w * dot(&self.h[row], other);
            }
            let hit = (expected_kappa + P0 * pos_mass) * self.inv_z;
            let miss = ((pos_mass - expected_kappa) / k_minus_1 + P0 * pos_mass) * self.inv_z;
            base += ctx[c] * miss;
            *qc = ctx[c] * (hit - miss);
            ambiguity += ctx[c] * expected_h;
        }
        q.iter_mut().for_each(|v| *v += base);
        ambiguity
    }
    fn summary_len(&self, factor: usize) -> usize {
        match (&self.rank_one, factor) {
            (None, _) => 0,
            (Some(_), OWN) => 4,
            (Some(_), OTHER) => 4 + self.n_ctx * self.n,
            _ => 0,
        }
    }
    /// Own position: `[Σ x main_B, Σ x main_R, Σ x first_B, Σ x first_R]`. Other's position:
    /// `[Σ_{s'>1} x other_B, Σ_{s'>1} x other_R, x(1) other_B(1), x(1) other_R(1)]` followed by
    /// `yh[c][s] = Σ_s' H_c(s, s') x(s')`. All linear in `x`.
    fn summarise(&self, factor: usize, x: &[f64], out: &mut [f64]) {
        let Some(r1) = &self.rank_one else { return };
        let n = self.n;
        if factor == OWN {
            out[..4].iter_mut().for_each(|v| *v = 0.0);
            for (s, &w) in x.iter().enumerate() {
                out[0] += w * r1.main[s][0];
                out[1] += w * r1.main[s][1];
                out[2] += w * r1.first[s][0];
                out[3] += w * r1.first[s][1];
            }
        } else {
            out[0] = 0.0;
            out[1] = 0.0;
            for (o, &w) in x.iter().enumerate().skip(1) {
                out[0] += w * r1.other[o][0];
                out[1] += w * r1.other[o][1];
            }
            out[2] = x[0] * r1.other[0][0];
            out[3] = x[0] * r1.other[0][1];
            // The dots of the distinct rows first, then spread from the last row down: row i
            // only reads slot h_row_of[i] <= i, which no later (smaller) i has overwritten.
            let yh = &mut out[4..4 + self.n_ctx * n];
            let n_distinct = r1.h_distinct.len() / n.max(1);
            dot_rows(&r1.h_distinct, &x[..n], &mut yh[..n_distinct]);
            for (i, &d) in r1.h_row_of.iter().enumerate().rev() {
                yh[i] = yh[d];
            }
        }
    }
    fn expected_terms(&self, x: &Predicted<'_>, ln_c: &[f64], q: &mut [f64]) -> (f64, f64) {
        let Some(r1) = &self.rank_one else {
            let neg_entropy = self.predict(x.beliefs, q);
            return (risk_of(q, ln_c), neg_entropy);
        };
        let (own, ctx) = (x.beliefs[OWN], x.beliefs[CTX]);
        let n = self.n;
        let pos_mass = x.masses[OWN] * x.masses[OTHER];
        let (so, sx) = (x.summaries[OWN], x.summaries[OTHER]);
        let k_minus_1 = self.n_ctx as f64 - 1.0;
        let (mut base, mut ambiguity) = (0.0, 0.0);
        // q first holds E[H_c] = own · yh[c] (the same bits as `dot(own, yh[c])`).
        dot_rows(&sx[4..4 + self.n_ctx * n], &own[..n], q);
        for (c, qc) in q.iter_mut().enumerate() {
            let expected_h = *qc;
            let (g, h) = r1.goals[c];
            let expected_kappa = so[g] * sx[h] + so[2 + g] * sx[2 + h];
            let hit = (expected_kappa + P0 * pos_mass) * self.inv_z;
            let miss = ((pos_mass - expected_kappa) / k_minus_1 + P0 * pos_mass) * self.inv_z;
            base += ctx[c] * miss;
            *qc = ctx[c] * (hit - miss);
            ambiguity += ctx[c] * expected_h;
        }
        q.iter_mut().for_each(|v| *v += base);
        (risk_of(q, ln_c), ambiguity)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cue_summary_of_shared_rows_is_each_rows_own_dot_bit_for_bit() {
        // Two contexts over five cells; rows of equal salience repeat, as in the maze.
        let (n, n_ctx) = (5, 2);
        let levels = [0.9, 0.3, 0.9, 0.6, 0.3];
        let kappa: Vec<Vec<Vec<f64>>> = (0..n_ctx)
            .map(|c| (0..n).map(|s| (0..n).map(|o| levels[s] * levels[(o + c) % n]).collect()).collect())
            .collect();
        let pair = |v: f64| -> Pair { [v, 1.0 - v] };
        let pairs: Vec<Pair> = levels.iter().map(|&v| pair(v)).collect();
        let cue =
            JointGoalCue::new(&kappa, false).with_rank_one(pairs.clone(), pairs.clone(), pairs, vec![(0, 0), (1, 1)]);
        let distinct = cue.rank_one.as_ref().map_or(0, |r1| r1.h_distinct.len() / n);
        assert!(distinct < n_ctx * n, "the test needs repeated rows ({distinct} distinct)");
        let x = [0.31, 1e-7, 0.2, 0.4899999, 0.0000001];
        let mut out = vec![f64::NAN; cue.summary_len(OTHER)];
        cue.summarise(OTHER, &x, &mut out);
        for (i, row) in cue.h.chunks_exact(n).enumerate() {
            assert_eq!(out[4 + i].to_bits(), dot(row, &x).to_bits(), "row {i}");
        }
    }
}
