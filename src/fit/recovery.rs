//! Parameter recovery (issue 12 item 3): simulated participants with parameters drawn over a
//! stated range, each fitted as a recorded one, and how well the fits recover the truth
//! (correlation on the search scale, bias, interval coverage).
//!
//! Draws: participant `j` (1-based) takes its true values from ChaCha20 key
//! `seed_from_u64(seed)`, stream `j`, uniform on each parameter's search scale within its
//! range, in the order of the parameters given; its session is run 1 of the experiment with
//! seed `seed + j`.

use super::estimate::{fit, FitSpec};
use super::filter::LikelihoodMethod;
use super::mean_field_seat::simulated_mean_field_record;
use super::params::FitParam;
use super::simulated::simulated_record;
use crate::dyad::Experiment;
use crate::error::SimError;
use crate::maze::Seat;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha20Rng;

/// One parameter of one simulated participant.
#[derive(Debug, Clone, PartialEq)]
pub struct RecoveryRow {
    /// 1-based participant.
    pub participant: usize,
    /// The seed its session was simulated with.
    pub session_seed: u64,
    /// The parameter.
    pub param: FitParam,
    /// Its true value.
    pub truth: f64,
    /// Its estimate.
    pub estimate: f64,
    /// The 95% interval.
    pub ci95: (f64, f64),
    /// Moves fitted.
    pub n_moves: usize,
    /// The log-likelihood at the estimates.
    pub log_likelihood: f64,
}

impl RecoveryRow {
    /// Whether the interval holds the truth.
    pub fn covered(&self) -> bool {
        self.ci95.0 <= self.truth && self.truth <= self.ci95.1
    }
}

/// How well one parameter was recovered.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RecoveryStats {
    /// The parameter.
    pub param: FitParam,
    /// Participants.
    pub n: usize,
    /// Pearson correlation of true and estimated values on the search scale.
    pub correlation: f64,
    /// Mean of estimate − truth on the search scale.
    pub bias: f64,
    /// Root mean square of estimate − truth on the search scale.
    pub rmse: f64,
    /// Share of intervals that hold the truth.
    pub coverage: f64,
}

/// The range participants are drawn from: the given one, or the middle half of the search
/// range on its scale.
pub fn truth_range(p: FitParam, given: Option<(f64, f64)>) -> (f64, f64) {
    given.unwrap_or_else(|| {
        let s = p.scale();
        let (lo, hi) = (s.to_search(p.range().0), s.to_search(p.range().1));
        let quarter = (hi - lo) / 4.0;
        (s.from_search(lo + quarter), s.from_search(hi - quarter))
    })
}

/// The true values of participant `j`, one per `(param, range)`.
pub fn truths(seed: u64, j: usize, ranges: &[(FitParam, (f64, f64))]) -> Vec<f64> {
    let mut rng = ChaCha20Rng::seed_from_u64(seed);
    rng.set_stream(j as u64);
    ranges
        .iter()
        .map(|&(p, (lo, hi))| {
            let s = p.scale();
            let u: f64 = rng.random();
            s.from_search(s.to_search(lo) + u * (s.to_search(hi) - s.to_search(lo)))
        })
        .collect()
}

/// Who the simulated participants are.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cohort {
    /// How many.
    pub participants: usize,
    /// The seed of their true values and sessions (see the module's draws).
    pub seed: u64,
    /// The agent that plays them: the reference agent (`ParticleFilter`) or the mean-field
    /// agent (`MeanField`, decision 0029). The model a likelihood fits is the one that tests
    /// it; the other one tests it under misspecification.
    pub agent: LikelihoodMethod,
}

/// Simulates and fits the `cohort`'s participants in `seat` of `exp`; `done` is called after
/// each.
pub fn recover(
    exp: &Experiment,
    seat: Seat,
    ranges: &[(FitParam, (f64, f64))],
    cohort: &Cohort,
    spec: &FitSpec,
    mut done: impl FnMut(usize),
) -> Result<Vec<RecoveryRow>, SimError> {
    let seed = cohort.seed;
    let mut rows = Vec::with_capacity(cohort.participants * ranges.len());
    for j in 1..=cohort.participants {
        let truth = truths(seed, j, ranges);
        let mut simulated = exp.clone();
        simulated.seed = seed.wrapping_add(j as u64);
        let mut settings = spec.settings;
        for (&(p, _), &x) in ranges.iter().zip(&truth) {
            p.set(&mut simulated, seat, &mut settings, x);
        }
        // The simulated agent has no lapse: it is the model. The fit starts from `exp`.
        let record = match cohort.agent {
            LikelihoodMethod::ParticleFilter => simulated_record(&simulated, 1, seat)?,
            LikelihoodMethod::MeanField => simulated_mean_field_record(&simulated, 1, seat)?,
        };
        let mut fitted_exp = exp.clone();
        fitted_exp.seed = simulated.seed;
        let fitted = fit(&fitted_exp, &record, spec)?;
        for ((&(p, _), &x), e) in ranges.iter().zip(&truth).zip(&fitted.estimates) {
            rows.push(RecoveryRow {
                participant: j,
                session_seed: simulated.seed,
                param: p,
                truth: x,
                estimate: e.estimate,
                ci95: e.ci95,
                n_moves: fitted.n_moves,
                log_likelihood: fitted.best.log_likelihood,
            });
        }
        done(j);
    }
    Ok(rows)
}

/// The recovery of `param` among `rows`.
pub fn stats(rows: &[RecoveryRow], param: FitParam) -> RecoveryStats {
    let s = param.scale();
    let pairs: Vec<(f64, f64)> =
        rows.iter().filter(|r| r.param == param).map(|r| (s.to_search(r.truth), s.to_search(r.estimate))).collect();
    let n = pairs.len();
    let nf = n as f64;
    let (mx, my) = (pairs.iter().map(|p| p.0).sum::<f64>() / nf, pairs.iter().map(|p| p.1).sum::<f64>() / nf);
    let cov: f64 = pairs.iter().map(|(x, y)| (x - mx) * (y - my)).sum();
    let (vx, vy): (f64, f64) =
        (pairs.iter().map(|(x, _)| (x - mx).powi(2)).sum(), pairs.iter().map(|(_, y)| (y - my).powi(2)).sum());
    let covered = rows.iter().filter(|r| r.param == param && r.covered()).count();
    RecoveryStats {
        param,
        n,
        correlation: cov / (vx * vy).sqrt(),
        bias: pairs.iter().map(|(x, y)| y - x).sum::<f64>() / nf,
        rmse: (pairs.iter().map(|(x, y)| (y - x).powi(2)).sum::<f64>() / nf).sqrt(),
        coverage: covered as f64 / nf,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn truths_are_drawn_within_the_range_on_the_search_scale_and_reproducibly() {
        let ranges = [(FitParam::Alpha, truth_range(FitParam::Alpha, None)), (FitParam::Lambda, (0.1, 0.9))];
        let (lo, hi) = ranges[0].1;
        assert!((lo.log2() - 3.25).abs() < 1e-9 && (hi.log2() - 7.75).abs() < 1e-9, "{lo} {hi}");
        let all: Vec<Vec<f64>> = (1..=200).map(|j| truths(4, j, &ranges)).collect();
        assert!(all.iter().all(|t| (lo..=hi).contains(&t[0]) && (0.1..=0.9).contains(&t[1])));
        // Uniform on the log scale: about half below the geometric middle.
        let below = all.iter().filter(|t| t[0] < (lo * hi).sqrt()).count();
        assert!((70..130).contains(&below), "{below} of 200");
        assert_eq!(truths(4, 7, &ranges), all[6]);
        assert_ne!(truths(5, 7, &ranges), all[6]);
    }

    #[test]
    fn stats_are_the_correlation_bias_and_coverage_on_the_search_scale() {
        let row = |j: usize, truth: f64, estimate: f64, ci95: (f64, f64)| RecoveryRow {
            participant: j,
            session_seed: 0,
            param: FitParam::Alpha,
            truth,
            estimate,
            ci95,
            n_moves: 1,
            log_likelihood: 0.0,
        };
        let rows =
            [row(1, 8.0, 16.0, (10.0, 20.0)), row(2, 32.0, 64.0, (20.0, 80.0)), row(3, 128.0, 256.0, (100.0, 300.0))];
        let s = stats(&rows, FitParam::Alpha);
        assert!((s.correlation - 1.0).abs() < 1e-12);
        assert!((s.bias - 2f64.ln()).abs() < 1e-12 && (s.rmse - 2f64.ln()).abs() < 1e-12);
        assert!((s.coverage - 2.0 / 3.0).abs() < 1e-12);
    }
}
