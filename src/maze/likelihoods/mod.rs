//! The joint maze's likelihoods A1..A4 (MODEL.md §4) as structured [`Likelihood`]s.
//!
//! Hidden factors are `[own position, context, other's position]`. Each mapping depends on only
//! some factors, so the predicted outcome `q_g = Σ_s A_g[·|s] Π_f x_f` reduces to sums over
//! 21, 441 or 4·441 entries instead of 1 764 joint states (MODEL.md §17.3). The sums are
//! algebraically identical to the dense ones; tests compare them with [`DenseLikelihood`].
//!
//! [`DenseLikelihood`]: crate::engine::DenseLikelihood

mod cue;

pub use cue::JointGoalCue;

use super::salience::Pair;
use crate::engine::likelihood::risk_of;
use crate::engine::numeric::{dot, dot_rows, ln_eps, sum, LN_EPS, P0};
use crate::engine::{Likelihood, Predicted};

const OWN: usize = 0;
const CTX: usize = 1;
const OTHER: usize = 2;

/// Below this `|u|`, [`ln1p_small`] is used instead of a logarithm.
const SERIES_LIMIT: f64 = 1e-2;

/// `ln(1 + u)` for `|u| < 1e-2` by its series to u⁸ (truncation error below 1.2e-19).
#[inline]
fn ln1p_small(u: f64) -> f64 {
    u * (1.0 - u * (0.5 - u * (1.0 / 3.0 - u * (0.25 - u * (0.2 - u * (1.0 / 6.0 - u * (1.0 / 7.0 - u * 0.125)))))))
}

fn neg_entropy(col: &[f64]) -> f64 {
    col.iter().map(|&a| a * ln_eps(a)).sum()
}

/// A1: the agent observes its own position, `A1[o|s] = δ(o, s)` plus leakage.
#[derive(Debug, Clone)]
pub struct OwnPosition {
    on: f64,
    off: f64,
    ln_on: f64,
    ln_off: f64,
    h: f64,
    n: usize,
}

impl OwnPosition {
    /// For `n` locations.
    pub fn new(n: usize) -> Self {
        let z = (1.0 + P0) + (n as f64 - 1.0) * P0;
        let (on, off) = ((1.0 + P0) / z, P0 / z);
        let h = on * ln_eps(on) + (n as f64 - 1.0) * off * ln_eps(off);
        Self { on, off, ln_on: ln_eps(on), ln_off: ln_eps(off), h, n }
    }
}

impl Likelihood for OwnPosition {
    fn n_outcomes(&self) -> usize {
        self.n
    }
    fn prob(&self, o: usize, s: &[usize]) -> f64 {
        if o == s[OWN] {
            self.on
        } else {
            self.off
        }
    }
    fn ln_prob(&self, o: usize, s: &[usize]) -> f64 {
        if o == s[OWN] {
            self.ln_on
        } else {
            self.ln_off
        }
    }
    fn predict(&self, x: &[&[f64]], q: &mut [f64]) -> f64 {
        let own_mass = sum(x[OWN]);
        let rest = sum(x[CTX]) * sum(x[OTHER]);
        for (qo, &xo) in q.iter_mut().zip(x[OWN]) {
            *qo = (self.off * own_mass + (self.on - self.off) * xo) * rest;
        }
        self.h * own_mass * rest
    }
    fn summary_len(&self, factor: usize) -> usize {
        if factor == OWN {
            2
        } else {
            0
        }
    }
    fn summary_is_linear(&self, _factor: usize) -> bool {
        false
    }
    /// `[Σ_o r ln(r + ε), Σ_o r]` with `r[o] = Σ_s A1[o|s] x(s)`.
    fn summarise(&self, _factor: usize, x: &[f64], out: &mut [f64]) {
        let mass = sum(x);
        let (mut rl, mut rs) = (0.0, 0.0);
        // Cells that only received the uniform leak share bit-identical values: reuse their log.
        let mut seen = [(f64::NAN, 0.0); 4];
        let mut next = 0;
        for &xo in x {
            let r = self.off * mass + (self.on - self.off) * xo;
            let ln_r = match seen.iter().find(|(v, _)| *v == r) {
                Some(&(_, l)) => l,
                None => {
                    let l = ln_eps(r);
                    seen[next] = (r, l);
                    next = (next + 1) % seen.len();
                    l
                }
            };
            rl += r * ln_r;
            rs += r;
        }
        out[0] = rl;
        out[1] = rs;
    }
    fn expected_terms(&self, x: &Predicted<'_>, ln_c: &[f64], _q: &mut [f64]) -> (f64, f64) {
        let (own, summary) = (x.beliefs[OWN], x.summaries[OWN]);
        let own_mass = x.masses[OWN];
        let m = x.masses[CTX] * x.masses[OTHER];
        // q = m·r with m = 1 up to rounding: ln(m r + ε) = ln r + ln m + O(ε |m − 1| / r).
        let c_total = sum(ln_c);
        let r_dot_c = self.off * own_mass * c_total + (self.on - self.off) * dot(own, ln_c);
        // ln m for m = 1 ± rounding: the series is exact there and cheaper than ln.
        let ln_m = if (m - 1.0).abs() < SERIES_LIMIT { ln1p_small(m - 1.0) } else { m.ln() };
        let risk = m * (summary[0] + ln_m * summary[1]) - m * r_dot_c;
        (risk, self.h * own_mass * m)
    }
}

/// How A2 spreads the probability of a wrong position (MODEL.md §4.2, §15 row 6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WrongMass {
    /// `1 − val` on each wrong outcome (the code).
    #[default]
    PerOutcome,
    /// `(1 − val)/(n − 1)` on each wrong outcome (the paper's reading).
    Spread,
}

/// A2: the other's position, observed correctly with certainty `val(s, s')`; depends on the
/// own and the other's position only.
#[derive(Debug, Clone)]
pub struct OtherPosition {
    n: usize,
    /// `right[s * n + s']`: probability of observing `s'` when the other is at `s'`.
    right: Vec<f64>,
    wrong: Vec<f64>,
    ln_right: Vec<f64>,
    ln_wrong: Vec<f64>,
    h: Vec<f64>,
}

impl OtherPosition {
    /// From `val[s][s']`.
    pub fn new(val: &[Vec<f64>], mass: WrongMass) -> Self {
        let n = val.len();
        let cap = n * n;
        let (mut right, mut wrong, mut h) = (Vec::with_capacity(cap), Vec::with_capacity(cap), Vec::with_capacity(cap));
        for row in val {
            for &v in row {
                let w_raw = match mass {
                    WrongMass::PerOutcome => 1.0 - v,
                    WrongMass::Spread => (1.0 - v) / (n as f64 - 1.0),
                };
                let z = (v + P0) + (n as f64 - 1.0) * (w_raw + P0);
                let (r, w) = ((v + P0) / z, (w_raw + P0) / z);
                right.push(r);
                wrong.push(w);
                h.push(r * ln_eps(r) + (n as f64 - 1.0) * w * ln_eps(w));
            }
        }
        let ln_right = right.iter().map(|&v| ln_eps(v)).collect();
        let ln_wrong = wrong.iter().map(|&v| ln_eps(v)).collect();
        Self { n, right, wrong, ln_right, ln_wrong, h }
    }
}

/// A2's risk term of an outcome with `q = R + extra`: by the series when `|u| < 1e-2`
/// (u = (extra + ε)/R), else with a logarithm.
#[cold]
fn far_term(extra: f64, reference: f64, inv_ref: f64, ln_ref: f64, ln_c: f64) -> f64 {
    let qo = reference + extra;
    let u = (extra + LN_EPS) * inv_ref;
    let ln_q = if u.abs() < SERIES_LIMIT { ln_ref + ln1p_small(u) } else { ln_eps(qo) };
    qo * (ln_q - ln_c)
}

impl Likelihood for OtherPosition {
    fn n_outcomes(&self) -> usize {
        self.n
    }
    fn prob(&self, o: usize, s: &[usize]) -> f64 {
        let i = s[OWN] * self.n + s[OTHER];
        if o == s[OTHER] {
            self.right[i]
        } else {
            self.wrong[i]
        }
    }
    fn ln_prob(&self, o: usize, s: &[usize]) -> f64 {
        let i = s[OWN] * self.n + s[OTHER];
        if o == s[OTHER] {
            self.ln_right[i]
        } else {
            self.ln_wrong[i]
        }
    }
    fn predict(&self, x: &[&[f64]], q: &mut [f64]) -> f64 {
        let n = self.n;
        let mut sums = vec![0.0; 3 * n];
        self.summarise(OWN, x[OWN], &mut sums);
        let (y, w, hh) = (&sums[..n], &sums[n..2 * n], &sums[2 * n..]);
        let (other, ctx_mass) = (x[OTHER], sum(x[CTX]));
        let base = dot(other, y);
        for (o, qo) in q.iter_mut().enumerate() {
            *qo = ctx_mass * (base + other[o] * w[o]);
        }
        ctx_mass * dot(other, hh)
    }
    fn summary_len(&self, factor: usize) -> usize {
        if factor == OWN {
            3 * self.n
        } else {
            0
        }
    }
    /// `[y, w, hh]` with `y[s'] = Σ_s x(s) wrong(s,s')`, `w = Σ_s x(s)(right − wrong)(s,s')`,
    /// `hh[s'] = Σ_s x(s) H(s,s')`: everything A2 needs from the own-position belief.
    fn summarise(&self, _factor: usize, x: &[f64], out: &mut [f64]) {
        let n = self.n;
        out.iter_mut().for_each(|v| *v = 0.0);
        let (y, rest) = out.split_at_mut(n);
        let (w, hh) = rest.split_at_mut(n);
        for (s, &xs) in x.iter().enumerate() {
            let row = s * n..(s + 1) * n;
            for ((((yi, wi), hi), (&wr, &ri)), &he) in y
                .iter_mut()
                .zip(w.iter_mut())
                .zip(hh.iter_mut())
                .zip(self.wrong[row.clone()].iter().zip(&self.right[row.clone()]))
                .zip(&self.h[row])
            {
                *yi += xs * wr;
                *wi += xs * (ri - wr);
                *hi += xs * he;
            }
        }
    }
    fn expected_terms(&self, x: &Predicted<'_>, ln_c: &[f64], q: &mut [f64]) -> (f64, f64) {
        let n = self.n;
        let s = x.summaries[OWN];
        let (y, w, hh) = (&s[..n], &s[n..2 * n], &s[2 * n..3 * n]);
        let other = x.beliefs[OTHER];
        let ctx_mass = x.masses[CTX];
        let reference = ctx_mass * dot(other, y);
        if !(reference > 0.0 && reference.is_finite()) {
            let neg_entropy = self.predict(x.beliefs, q);
            return (risk_of(q, ln_c), neg_entropy);
        }
        // q[o] + ε = R (1 + u_o): most outcomes sit within 1% of R, where ln1p is a series.
        let ln_ref = reference.ln();
        let inv_ref = 1.0 / reference;
        // Every outcome's term by the series first, branch-free so that it vectorises (each
        // lane is the scalar expression; NaN marks a lane far from R), then those again with a
        // logarithm; the sum runs in outcome order.
        let terms = &mut q[..n];
        for (((t, &xo), &wo), &co) in terms.iter_mut().zip(&other[..n]).zip(&w[..n]).zip(&ln_c[..n]) {
            let extra = ctx_mass * xo * wo;
            let qo = reference + extra;
            let u = (extra + LN_EPS) * inv_ref;
            let term = qo * ((ln_ref + ln1p_small(u)) - co);
            *t = if u.abs() < SERIES_LIMIT { term } else { f64::NAN };
        }
        let mut risk = 0.0;
        for (o, &t) in terms.iter().enumerate() {
            risk +=
                if t.is_nan() { far_term(ctx_mass * other[o] * w[o], reference, inv_ref, ln_ref, ln_c[o]) } else { t };
        }
        (risk, ctx_mass * dot(other, hh))
    }
}

/// Column kinds of A4 (rows lose, neutral, win).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Row 1.
    Lose = 0,
    /// Row 2.
    Neutral = 1,
    /// Row 3.
    Win = 2,
}

/// A4: the task outcome (MODEL.md §4.4): neutral off the goals, lose on a goal, win at a few
/// listed (own, context, other) states.
#[derive(Debug, Clone)]
pub struct TaskOutcome {
    cols: [[f64; 3]; 3],
    ln_cols: [[f64; 3]; 3],
    h: [f64; 3],
    default_by_own: Vec<Outcome>,
    wins: Vec<(usize, usize, usize)>,
    /// `wins_at[own]`: the (context, other) of the wins with that own position, so a lookup
    /// scans only those.
    wins_at: Vec<Vec<(usize, usize)>>,
}

impl TaskOutcome {
    /// `default_by_own[s]` is the column of own position `s`; `wins` lists (own, context,
    /// other) states whose column is "win".
    pub fn new(default_by_own: Vec<Outcome>, wins: Vec<(usize, usize, usize)>) -> Self {
        let mut cols = [[0.0; 3]; 3];
        let mut ln_cols = [[0.0; 3]; 3];
        let mut h = [0.0; 3];
        for kind in 0..3 {
            let raw: Vec<f64> = (0..3).map(|o| if o == kind { 1.0 } else { 0.0 }).collect();
            let z: f64 = raw.iter().map(|v| v + P0).sum();
            for o in 0..3 {
                cols[kind][o] = (raw[o] + P0) / z;
                ln_cols[kind][o] = ln_eps(cols[kind][o]);
            }
            h[kind] = neg_entropy(&cols[kind]);
        }
        let mut wins_at = vec![Vec::new(); default_by_own.len()];
        for &(own, c, other) in &wins {
            if let Some(at) = wins_at.get_mut(own) {
                at.push((c, other));
            }
        }
        Self { cols, ln_cols, h, default_by_own, wins, wins_at }
    }

    fn kind(&self, s: &[usize]) -> usize {
        if self.wins_at.get(s[OWN]).is_some_and(|at| at.contains(&(s[CTX], s[OTHER]))) {
            Outcome::Win as usize
        } else {
            self.default_by_own[s[OWN]] as usize
        }
    }
}

impl Likelihood for TaskOutcome {
    fn n_outcomes(&self) -> usize {
        3
    }
    fn prob(&self, o: usize, s: &[usize]) -> f64 {
        self.cols[self.kind(s)][o]
    }
    fn ln_prob(&self, o: usize, s: &[usize]) -> f64 {
        self.ln_cols[self.kind(s)][o]
    }
    fn predict(&self, x: &[&[f64]], q: &mut [f64]) -> f64 {
        let rest = sum(x[CTX]) * sum(x[OTHER]);
        let mut by_kind = [0.0; 3];
        for (s, &w) in x[OWN].iter().enumerate() {
            by_kind[self.default_by_own[s] as usize] += w;
        }
        let mut weights = by_kind.map(|m| m * rest);
        for &(s, c, o) in &self.wins {
            let w = x[OWN][s] * x[CTX][c] * x[OTHER][o];
            weights[self.default_by_own[s] as usize] -= w;
            weights[Outcome::Win as usize] += w;
        }
        for (o, qo) in q.iter_mut().enumerate() {
            *qo = (0..3).map(|k| weights[k] * self.cols[k][o]).sum();
        }
        (0..3).map(|k| weights[k] * self.h[k]).sum()
    }
    fn summary_len(&self, factor: usize) -> usize {
        if factor == OWN {
            3
        } else {
            0
        }
    }
    /// Own-position mass on cells of each default column kind (lose, neutral, win).
    fn summarise(&self, _factor: usize, x: &[f64], out: &mut [f64]) {
        out.iter_mut().for_each(|v| *v = 0.0);
        for (s, &w) in x.iter().enumerate() {
            out[self.default_by_own[s] as usize] += w;
        }
    }
    fn expected_terms(&self, x: &Predicted<'_>, ln_c: &[f64], q: &mut [f64]) -> (f64, f64) {
        let rest = x.masses[CTX] * x.masses[OTHER];
        let by_kind = x.summaries[OWN];
        let mut weights = [by_kind[0] * rest, by_kind[1] * rest, by_kind[2] * rest];
        let b = x.beliefs;
        for &(s, c, o) in &self.wins {
            let w = b[OWN][s] * b[CTX][c] * b[OTHER][o];
            weights[self.default_by_own[s] as usize] -= w;
            weights[Outcome::Win as usize] += w;
        }
        for (o, qo) in q.iter_mut().enumerate() {
            *qo = (0..3).map(|k| weights[k] * self.cols[k][o]).sum();
        }
        (risk_of(q, ln_c), (0..3).map(|k| weights[k] * self.h[k]).sum())
    }
}
