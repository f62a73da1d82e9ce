//! Seeded batches of runs, in parallel across cores, deterministic whatever the thread count:
//! run `r` (1-based) always uses the ChaCha20 streams `3·r + k` of the batch seed (decision
//! 0002), and results are collected in run order.

use crate::dyad::{Experiment, SeededDraws, TrialRecord};
use crate::error::SimError;
use crate::protocol::run_trials;
use rayon::prelude::*;

/// Runs the `exp.runs` runs of `exp` (seeded with `exp.seed`) and hands each run's records to
/// `digest` (in a worker thread); returns the digests in run order. `progress` is called once per finished run.
pub fn run_batch<T, F, P>(exp: &Experiment, digest: F, progress: P) -> Result<Vec<T>, SimError>
where
    T: Send,
    F: Fn(usize, &[TrialRecord]) -> T + Sync,
    P: Fn() + Sync,
{
    (1..=exp.runs)
        .into_par_iter()
        .map(|run| {
            let records = run_trials(exp, run, |stream| SeededDraws::new(exp.seed, stream))?;
            let out = digest(run, &records);
            progress();
            Ok(out)
        })
        .collect()
}
