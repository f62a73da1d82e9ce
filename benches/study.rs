//! The full study of the issue: the five experiments of MODEL.md §11, 100 runs × 30 trials
//! each, with the `trials.csv` rows `simulate` writes (no steps), on ONE thread.
//! Run with `cargo bench --bench study`; prints seconds per experiment and in total.

use interactive_inference::analysis::{plan_classes, trial_metrics};
use interactive_inference::batch::run_batch;
use interactive_inference::config;
use interactive_inference::maze::Seat;
use interactive_inference::output::trials_csv;
use std::path::PathBuf;
use std::time::Instant;

/// Allocates through mimalloc, as the package's programs do (decision 0028).
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("pool");
    let files = [
        "sim1_leaderless.yaml",
        "sim1_no_interactive_inference.yaml",
        "sim2_leader_red.yaml",
        "sim2_leader_blue.yaml",
        "sim2_no_epistemic.yaml",
    ];
    let mut total = 0.0;
    let mut bytes = 0usize;
    for f in files {
        let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("config").join(f);
        let cfg = config::load(&path).expect("config");
        let exp = &cfg.experiment;
        let classes = [plan_classes(exp, Seat::White), plan_classes(exp, Seat::Grey)];
        let start = Instant::now();
        let rows = pool
            .install(|| {
                run_batch(
                    exp,
                    |r, recs| {
                        recs.iter()
                            .map(|t| trials_csv::row_line(&trial_metrics(exp, r, t, &classes)))
                            .collect::<String>()
                    },
                    || {},
                )
            })
            .expect("batch");
        let secs = start.elapsed().as_secs_f64();
        bytes += rows.iter().map(String::len).sum::<usize>();
        total += secs;
        println!("{:<36} {} runs x {} trials: {secs:.3} s", f, exp.runs, exp.trials);
    }
    println!("full study on one thread: {total:.3} s ({bytes} bytes of trials.csv rows)");
}
