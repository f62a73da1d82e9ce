//! Maximum-likelihood estimates with profile-likelihood intervals (decision 0025). Each
//! parameter is searched on a grid of its scale ([`FitParam::scale`]) within its range, the
//! best grid point is refined by the parabola through it and its neighbours, and the 95%
//! interval is where the log-likelihood stays within χ²₁(0.95)/2 = 1.92 of the maximum. The
//! same filter seed is used at every point (common random numbers), so differences between
//! points carry much less Monte-Carlo noise than the log-likelihoods themselves. Several
//! parameters are fitted by coordinate ascent (two sweeps); their intervals are then the
//! Laplace approximation's ([`super::laplace`]), or, where the Hessian is not negative
//! definite, each parameter's profile with the others at their estimates (said so).

use super::filter::{session_likelihood_sharing, table_memos, FilterSettings, SessionLikelihood};
use super::params::FitParam;
use super::record::SeatRecord;
use crate::dyad::Experiment;
use crate::dyad::TableMemos;
use crate::engine::numeric::argmax;
use crate::error::SimError;
use std::sync::Arc;

/// Half the 95% quantile of χ² with one degree of freedom.
pub const HALF_CHI2_95: f64 = 1.920_729_410_347_062;

/// What to fit and how.
#[derive(Debug, Clone)]
pub struct FitSpec {
    /// The parameters estimated, in order.
    pub params: Vec<FitParam>,
    /// Grid points per parameter.
    pub grid_points: usize,
    /// The likelihood's estimation (particles, islands, seed, lapse).
    pub settings: FilterSettings,
}

/// One parameter's estimate.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamEstimate {
    /// The parameter.
    pub param: FitParam,
    /// Its maximum-likelihood value.
    pub estimate: f64,
    /// The 95% profile-likelihood interval.
    pub ci95: (f64, f64),
    /// Whether an end of the interval is the end of the range searched (the likelihood had
    /// not fallen by 1.92 there).
    pub open: (bool, bool),
    /// The profile: (value, log-likelihood) at each grid point.
    pub profile: Vec<(f64, f64)>,
}

/// How the intervals were found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IntervalMethod {
    /// One parameter: its profile likelihood.
    Profile,
    /// Several: the Laplace approximation at the joint estimate.
    Laplace,
    /// Several, the Hessian not negative definite: each profile with the others held.
    Conditional,
}

impl IntervalMethod {
    /// What `fit.json` says.
    pub fn describe(self) -> &'static str {
        match self {
            IntervalMethod::Profile => "profile likelihood: a drop of 1.92 (chi-squared 1 df, 95%)",
            IntervalMethod::Laplace => "Laplace: ±1.96 sd from the inverse Hessian of the log-likelihood, search scale",
            IntervalMethod::Conditional => {
                "likelihood drop of 1.92 with the others at their estimates (the Hessian was not negative definite)"
            }
        }
    }
}

/// A fitted session.
#[derive(Debug, Clone)]
pub struct Fit {
    /// How the intervals were found.
    pub interval_method: IntervalMethod,
    /// One estimate per fitted parameter.
    pub estimates: Vec<ParamEstimate>,
    /// The likelihood at the estimates.
    pub best: SessionLikelihood,
    /// Moves scored.
    pub n_moves: usize,
    /// Akaike's criterion, `2k − 2 ln L`.
    pub aic: f64,
    /// Schwarz's criterion, `k ln n − 2 ln L`.
    pub bic: f64,
    /// Log-likelihood evaluations made.
    pub evaluations: usize,
}

struct Problem<'a> {
    exp: Experiment,
    record: &'a SeatRecord,
    settings: FilterSettings,
    evaluations: usize,
    /// Models and policy values shared by every likelihood of this fit: they differ only in
    /// the fitted parameters, which neither reads (decision 0026).
    tables: Arc<TableMemos>,
}

impl Problem<'_> {
    fn set(&mut self, p: FitParam, x: f64) {
        p.set(&mut self.exp, self.record.seat, &mut self.settings, x);
    }

    fn at(&mut self, p: FitParam, x: f64) -> Result<SessionLikelihood, SimError> {
        self.set(p, x);
        self.likelihood()
    }

    fn likelihood(&mut self) -> Result<SessionLikelihood, SimError> {
        self.evaluations += 1;
        session_likelihood_sharing(&self.exp, self.record, &self.settings, &self.tables)
    }
}

/// Fits `spec.params` of `exp`'s agent in `record.seat` to the recorded moves.
pub fn fit(exp: &Experiment, record: &SeatRecord, spec: &FitSpec) -> Result<Fit, SimError> {
    if record.n_moves() == 0 {
        return Err(SimError::Draw(format!("the {} seat made no recorded move to fit", record.seat)));
    }
    let mut problem =
        Problem { exp: exp.clone(), record, settings: spec.settings, evaluations: 0, tables: table_memos() };
    let sweeps = if spec.params.len() > 1 { 2 } else { 1 };
    let mut estimates: Vec<ParamEstimate> = Vec::new();
    // The last profile's best point is where every parameter is at its estimate.
    let mut at_estimates = None;
    for _ in 0..sweeps {
        estimates.clear();
        for &p in &spec.params {
            let (e, likelihood) = profile(&mut problem, p, spec.grid_points.max(3))?;
            problem.set(p, e.estimate);
            estimates.push(e);
            at_estimates = Some(likelihood);
        }
    }
    let best = match at_estimates {
        Some(likelihood) => likelihood,
        None => problem.likelihood()?,
    };
    let interval_method = match spec.params.len() {
        0 | 1 => IntervalMethod::Profile,
        _ => joint_intervals(&mut problem, &mut estimates, spec.grid_points.max(3), best.log_likelihood)?,
    };
    let k = spec.params.len() as f64;
    let n = record.n_moves();
    let aic = 2.0 * k - 2.0 * best.log_likelihood;
    let bic = k * (n as f64).ln() - 2.0 * best.log_likelihood;
    Ok(Fit { interval_method, estimates, best, n_moves: n, aic, bic, evaluations: problem.evaluations })
}

/// The Laplace intervals of several estimates (steps of one grid spacing), clamped to the
/// ranges (an end there is open); the conditional ones stay where the Hessian is not
/// negative definite.
fn joint_intervals(
    problem: &mut Problem<'_>,
    estimates: &mut [ParamEstimate],
    points: usize,
    f0: f64,
) -> Result<IntervalMethod, SimError> {
    let search = |e: &ParamEstimate| e.param.scale().to_search(e.estimate);
    let z: Vec<f64> = estimates.iter().map(search).collect();
    let h: Vec<f64> = estimates
        .iter()
        .map(|e| {
            let (s, (lo, hi)) = (e.param.scale(), e.param.range());
            (s.to_search(hi) - s.to_search(lo)) / (points - 1) as f64
        })
        .collect();
    let params: Vec<_> = estimates.iter().map(|e| e.param).collect();
    let mut f = |point: &[f64]| -> Result<f64, SimError> {
        for (&p, &zi) in params.iter().zip(point) {
            problem.set(p, p.scale().from_search(zi));
        }
        Ok(problem.likelihood()?.log_likelihood)
    };
    let intervals = super::laplace::laplace_intervals(&mut f, &z, &h, f0)?;
    for (e, &zi) in estimates.iter().zip(&z) {
        problem.set(e.param, e.param.scale().from_search(zi));
    }
    let Some(intervals) = intervals else { return Ok(IntervalMethod::Conditional) };
    for (e, (lo, hi)) in estimates.iter_mut().zip(intervals) {
        let (s, (min, max)) = (e.param.scale(), e.param.range());
        let (zmin, zmax) = (s.to_search(min), s.to_search(max));
        e.ci95 = (s.from_search(lo.max(zmin)), s.from_search(hi.min(zmax)));
        e.open = (lo <= zmin, hi >= zmax);
    }
    Ok(IntervalMethod::Laplace)
}

/// One parameter's profile on its grid, the refined maximum and the interval, with the
/// likelihood at the maximum.
fn profile(
    problem: &mut Problem<'_>,
    p: FitParam,
    points: usize,
) -> Result<(ParamEstimate, SessionLikelihood), SimError> {
    let scale = p.scale();
    let (lo, hi) = (scale.to_search(p.range().0), scale.to_search(p.range().1));
    let h = (hi - lo) / (points - 1) as f64;
    let z: Vec<f64> = (0..points).map(|i| lo + h * i as f64).collect();
    let mut ll = Vec::with_capacity(points);
    let mut best: Option<SessionLikelihood> = None;
    for &zi in &z {
        let at = problem.at(p, scale.from_search(zi))?;
        ll.push(at.log_likelihood);
        // The first largest, as `argmax` picks it.
        if best.as_ref().is_none_or(|b| at.log_likelihood > b.log_likelihood) {
            best = Some(at);
        }
    }
    let i = argmax(&ll);
    let mut best = best.ok_or_else(|| SimError::Draw("an empty grid".into()))?;
    let (mut z_best, mut ll_best) = (z[i], ll[i]);
    if i > 0 && i + 1 < points {
        let curvature = ll[i + 1] - 2.0 * ll[i] + ll[i - 1];
        if curvature < 0.0 {
            let vertex = z[i] - 0.5 * h * (ll[i + 1] - ll[i - 1]) / curvature;
            let vertex = vertex.clamp(z[i - 1], z[i + 1]);
            let at_vertex = problem.at(p, scale.from_search(vertex))?;
            if at_vertex.log_likelihood > ll_best {
                (z_best, ll_best) = (vertex, at_vertex.log_likelihood);
                best = at_vertex;
            }
        }
    }
    let threshold = ll_best - HALF_CHI2_95;
    let (ci_lo, open_lo) = crossing(&z, &ll, i, threshold, Side::Below);
    let (ci_hi, open_hi) = crossing(&z, &ll, i, threshold, Side::Above);
    let estimate = ParamEstimate {
        param: p,
        estimate: scale.from_search(z_best),
        ci95: (scale.from_search(ci_lo), scale.from_search(ci_hi)),
        open: (open_lo, open_hi),
        profile: z.iter().zip(&ll).map(|(&zi, &l)| (scale.from_search(zi), l)).collect(),
    };
    Ok((estimate, best))
}

#[derive(Clone, Copy)]
enum Side {
    Below,
    Above,
}

/// Where the profile first falls below `threshold` going from grid point `i` towards `side`
/// (linear between grid points); the grid's end, open, if it never does.
fn crossing(z: &[f64], ll: &[f64], i: usize, threshold: f64, side: Side) -> (f64, bool) {
    let step = |j: usize| -> Option<usize> {
        match side {
            Side::Below => j.checked_sub(1),
            Side::Above => (j + 1 < z.len()).then_some(j + 1),
        }
    };
    let mut j = i;
    while let Some(next) = step(j) {
        if ll[next] < threshold {
            let f = (ll[j] - threshold) / (ll[j] - ll[next]);
            return (z[j] + f * (z[next] - z[j]), false);
        }
        j = next;
    }
    (z[j], true)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_interval_is_where_the_profile_stays_within_1_92_of_its_maximum() {
        // A quadratic profile with curvature 1 at 0: the interval is ±√(2·1.92) = ±1.96.
        let z: Vec<f64> = (0..41).map(|i| -4.0 + 0.2 * i as f64).collect();
        let ll: Vec<f64> = z.iter().map(|v| -0.5 * v * v).collect();
        let (lo, open_lo) = crossing(&z, &ll, 20, -HALF_CHI2_95, Side::Below);
        let (hi, open_hi) = crossing(&z, &ll, 20, -HALF_CHI2_95, Side::Above);
        assert!((lo + 1.96).abs() < 0.01 && (hi - 1.96).abs() < 0.01, "{lo} {hi}");
        assert!(!open_lo && !open_hi);
        let flat = vec![0.0; 41];
        assert_eq!(crossing(&z, &flat, 20, -HALF_CHI2_95, Side::Above), (4.0, true));
    }
}
