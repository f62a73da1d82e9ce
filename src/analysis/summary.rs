//! Per-trial series across runs (MODEL.md §12): success and outcome fractions, strategy
//! fractions, belief alignment (KL, with the figures' percentile trimming), mean beliefs.

/// What the summary reads from one row of `trials.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialRow {
    /// 1-based run.
    pub run: usize,
    /// 1-based trial.
    pub trial: usize,
    /// `red`, `blue` or `fail`.
    pub outcome: String,
    /// M2 long, per seat; `None` for a trial that failed for a reason (no path class).
    pub long: [Option<bool>; 2],
    /// Perimeter path, per seat.
    pub perimeter: [bool; 2],
    /// M4, if defined.
    pub kl_step2: Option<f64>,
    /// Trial-start beliefs per seat.
    pub prior: [[f64; 4]; 2],
    /// Their entropies (bits).
    pub entropy: [f64; 2],
    /// First-step P(long) per seat.
    pub p_long: [f64; 2],
    /// White's first-step best long / pragmatic G.
    pub white_best: [Option<f64>; 2],
}

/// One trial's statistics across runs.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialSummary {
    /// 1-based trial.
    pub trial: usize,
    /// Number of runs with this trial.
    pub runs: usize,
    /// Fractions of runs: success, red, blue, fail.
    pub success: f64,
    /// Red successes.
    pub red: f64,
    /// Blue successes.
    pub blue: f64,
    /// Failures.
    pub fail: f64,
    /// M2 long fraction per seat (M3 for the leader), over the trials with a path class.
    pub long: [f64; 2],
    /// Runs in which this trial failed for a reason (no path class, no beliefs): left out of
    /// the path shares and the belief means.
    pub unclassed: usize,
    /// Perimeter fraction per seat.
    pub perimeter: [f64; 2],
    /// Mean KL over runs with a finite value.
    pub kl_mean: f64,
    /// Mean KL after dropping values outside the 2.5-97.5 percentiles (Fig. 4A, 6A).
    pub kl_trimmed_mean: f64,
    /// 2·std/√n of the trimmed values (the figures' band).
    pub kl_trimmed_band: f64,
    /// Mean trial-start belief per seat.
    pub prior: [[f64; 4]; 2],
    /// Mean entropy per seat (bits).
    pub entropy: [f64; 2],
    /// Mean first-step P(long) per seat.
    pub p_long: [f64; 2],
    /// White's best long G at t = 1: mean and std over runs.
    pub white_best_long_g: (f64, f64),
    /// White's best pragmatic G at t = 1: mean and std over runs.
    pub white_best_short_g: (f64, f64),
}

fn mean(v: &[f64]) -> f64 {
    if v.is_empty() {
        f64::NAN
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

fn std(v: &[f64]) -> f64 {
    if v.len() < 2 {
        return 0.0;
    }
    let m = mean(v);
    (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt()
}

/// MATLAB's `prctile`: sorted values sit at percentages `100 (i − 0.5) / n`, linear
/// interpolation in between, clamped outside.
pub fn percentile(sorted: &[f64], p: f64) -> f64 {
    let n = sorted.len();
    if n == 0 {
        return f64::NAN;
    }
    let pos = p / 100.0 * n as f64 - 0.5;
    if pos <= 0.0 {
        return sorted[0];
    }
    if pos >= (n - 1) as f64 {
        return sorted[n - 1];
    }
    let lo = pos.floor() as usize;
    let frac = pos - lo as f64;
    sorted[lo] + frac * (sorted[lo + 1] - sorted[lo])
}

/// Values within the 2.5-97.5 percentile range (the figures' outlier removal).
pub fn trimmed(values: &[f64]) -> Vec<f64> {
    let mut sorted: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    sorted.sort_by(f64::total_cmp);
    let (lo, hi) = (percentile(&sorted, 2.5), percentile(&sorted, 97.5));
    sorted.into_iter().filter(|&v| v >= lo && v <= hi).collect()
}

/// The values of the rows that were played (a trial that failed for a reason has no path class
/// and no beliefs).
fn played(values: &[f64], rows: &[&TrialRow]) -> Vec<f64> {
    values.iter().zip(rows).filter(|(_, r)| r.long[0].is_some()).map(|(&v, _)| v).collect()
}

/// Summaries for every trial number present, in order.
pub fn summarize(rows: &[TrialRow]) -> Vec<TrialSummary> {
    let max_trial = rows.iter().map(|r| r.trial).max().unwrap_or(0);
    (1..=max_trial)
        .filter_map(|trial| {
            let rs: Vec<&TrialRow> = rows.iter().filter(|r| r.trial == trial).collect();
            if rs.is_empty() {
                return None;
            }
            let n = rs.len() as f64;
            let frac = |f: &dyn Fn(&TrialRow) -> bool| rs.iter().filter(|r| f(r)).count() as f64 / n;
            let col = |f: &dyn Fn(&TrialRow) -> f64| rs.iter().map(|r| f(r)).collect::<Vec<f64>>();
            let kl: Vec<f64> = rs.iter().filter_map(|r| r.kl_step2).filter(|v| v.is_finite()).collect();
            let kl_t = trimmed(&kl);
            let opt = |i: usize| rs.iter().filter_map(|r| r.white_best[i]).collect::<Vec<f64>>();
            let (long_g, prag_g) = (opt(0), opt(1));
            Some(TrialSummary {
                trial,
                runs: rs.len(),
                success: frac(&|r| r.outcome != "fail"),
                red: frac(&|r| r.outcome == "red"),
                blue: frac(&|r| r.outcome == "blue"),
                fail: frac(&|r| r.outcome == "fail"),
                long: [0, 1].map(|i| {
                    let classed: Vec<bool> = rs.iter().filter_map(|r| r.long[i]).collect();
                    classed.iter().filter(|&&l| l).count() as f64 / classed.len() as f64
                }),
                unclassed: rs.iter().filter(|r| r.long[0].is_none()).count(),
                perimeter: [0, 1].map(|i| frac(&|r| r.perimeter[i])),
                kl_mean: mean(&kl),
                kl_trimmed_mean: mean(&kl_t),
                kl_trimmed_band: 2.0 * std(&kl_t) / (kl_t.len().max(1) as f64).sqrt(),
                prior: [0, 1].map(|i| [0, 1, 2, 3].map(|c| mean(&played(&col(&|r| r.prior[i][c]), &rs)))),
                entropy: [0, 1].map(|i| mean(&played(&col(&|r| r.entropy[i]), &rs))),
                p_long: [0, 1].map(|i| mean(&played(&col(&|r| r.p_long[i]), &rs))),
                white_best_long_g: (mean(&long_g), std(&long_g)),
                white_best_short_g: (mean(&prag_g), std(&prag_g)),
            })
        })
        .collect()
}

/// Mean of a per-trial statistic over trials `first..=last` (clamped to what exists),
/// weighting every trial equally.
pub fn block_mean(summaries: &[TrialSummary], first: usize, last: usize, f: impl Fn(&TrialSummary) -> f64) -> f64 {
    let v: Vec<f64> =
        summaries.iter().filter(|s| s.trial >= first && s.trial <= last).map(f).filter(|v| v.is_finite()).collect();
    mean(&v)
}

/// Per-run statistics: successes, and colour switches between consecutive successes (S2).
#[derive(Debug, Clone, PartialEq)]
pub struct RunSummary {
    /// 1-based run.
    pub run: usize,
    /// Successful trials.
    pub successes: usize,
    /// Red successes.
    pub red: usize,
    /// Blue successes.
    pub blue: usize,
    /// Changes of the successful colour.
    pub colour_switches: usize,
}

/// Per-run statistics in run order.
pub fn run_summaries(rows: &[TrialRow]) -> Vec<RunSummary> {
    let max_run = rows.iter().map(|r| r.run).max().unwrap_or(0);
    (1..=max_run)
        .filter_map(|run| {
            let mut rs: Vec<&TrialRow> = rows.iter().filter(|r| r.run == run).collect();
            if rs.is_empty() {
                return None;
            }
            rs.sort_by_key(|r| r.trial);
            let wins: Vec<&str> = rs.iter().map(|r| r.outcome.as_str()).filter(|o| *o != "fail").collect();
            Some(RunSummary {
                run,
                successes: wins.len(),
                red: wins.iter().filter(|o| **o == "red").count(),
                blue: wins.iter().filter(|o| **o == "blue").count(),
                colour_switches: wins.windows(2).filter(|w| w[0] != w[1]).count(),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentile_follows_matlab_prctile() {
        let v = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(percentile(&v, 50.0), 2.5);
        assert_eq!(percentile(&v, 0.0), 1.0);
        assert_eq!(percentile(&v, 100.0), 4.0);
        assert!((percentile(&v, 25.0) - 1.5).abs() < 1e-12);
    }

    #[test]
    fn trimming_drops_extremes_of_100_values() {
        let v: Vec<f64> = (1..=100).map(f64::from).collect();
        let t = trimmed(&v);
        assert_eq!(t.len(), 96);
        assert_eq!(t.first(), Some(&3.0));
    }
}
