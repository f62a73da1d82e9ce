//! Seeded batches of runs, in parallel across cores, deterministic whatever the thread count:
//! run `r` (1-based) always uses ChaCha20 stream `r` of the batch seed, and results are
//! collected in run order.

use crate::dyad::{run_trials, Experiment, SeededDraws, TrialRecord};
use crate::error::SimError;
use rayon::prelude::*;

/// Runs `runs` runs of `exp` and hands each run's records to `digest` (in a worker thread);
/// returns the digests in run order. `progress` is called once per finished run.
pub fn run_batch<T, F, P>(exp: &Experiment, seed: u64, runs: usize, digest: F, progress: P) -> Result<Vec<T>, SimError>
where
    T: Send,
    F: Fn(usize, &[TrialRecord]) -> T + Sync,
    P: Fn() + Sync,
{
    (1..=runs)
        .into_par_iter()
        .map(|run| {
            let mut draws = SeededDraws::new(seed, run as u64);
            let records = run_trials(exp, &mut draws)?;
            let out = digest(run, &records);
            progress();
            Ok(out)
        })
        .collect()
}
