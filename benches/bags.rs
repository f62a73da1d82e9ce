//! Bag throughput: writing the Sim 2 batch (100 runs × 30 trials, every topic) as a bag, the
//! cost of one checkpoint (pending messages, summary and footer rewritten), and reading the
//! bag back into trials.csv (`analyze`). One thread. Run with `cargo bench --bench bags`.

use interactive_inference::bag::{read_bag, write_runs, BagWriter};

/// A fixed start for the benchmark's bags (2026-01-01T00:00:00Z).
const BENCH_START_NS: u64 = 1_767_225_600_000_000_000;
use interactive_inference::batch::run_batch;
use interactive_inference::config;
use interactive_inference::maze::Seat;
use interactive_inference::maze::{planning_library, policy_table};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// Allocates through mimalloc, as the package's programs do (decision 0028).
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn median(mut v: Vec<Duration>) -> Duration {
    v.sort();
    v[v.len() / 2]
}

fn main() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("config/sim2_leader_red.yaml");
    let cfg = config::load(&path).expect("config");
    let exp = &cfg.experiment;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("pool");
    let records = pool.install(|| run_batch(exp, |_, recs| recs.to_vec(), || {})).expect("batch");
    let runs: Vec<_> = records.into_iter().enumerate().map(|(i, r)| (i + 1, r)).collect();
    let library = planning_library(&exp.plans, false);
    let tables =
        [policy_table(&library, Seat::White).expect("table"), policy_table(&library, Seat::Grey).expect("table")];
    let ids: Vec<Vec<u16>> = tables.iter().map(|t| (0..t.len()).map(|k| t.id(k)).collect()).collect();
    let mut custom = BTreeMap::new();
    custom.insert("config".to_string(), serde_yaml::to_string(&cfg.raw).expect("yaml"));
    let dir = std::env::temp_dir().join(format!("ii-bench-bag-{}", std::process::id()));
    let mut writes = Vec::new();
    for _ in 0..5 {
        let _ = std::fs::remove_dir_all(&dir);
        let start = Instant::now();
        let mut bag = BagWriter::create(&dir, custom.clone()).expect("bag");
        write_runs(&mut bag, &cfg, &runs, &ids, BENCH_START_NS).expect("write");
        bag.finish().expect("finish");
        writes.push(start.elapsed());
    }
    let bytes = std::fs::metadata(dir.join("bag_0.mcap")).expect("file").len();
    let mut reads = Vec::new();
    for _ in 0..5 {
        let start = Instant::now();
        let contents = read_bag(&dir).expect("read");
        reads.push(start.elapsed());
        assert!(contents.trials_csv.lines().count() > 3000);
    }
    // A checkpoint as the recorder makes it after a trial: one trial's messages pending.
    let ck_dir = dir.with_extension("ck");
    let _ = std::fs::remove_dir_all(&ck_dir);
    let mut bag = BagWriter::create(&ck_dir, custom).expect("bag");
    let one_trial = [(1, runs[0].1[..1].to_vec())];
    let mut checkpoints = Vec::new();
    for _ in 0..200 {
        write_runs(&mut bag, &cfg, &one_trial, &ids, BENCH_START_NS).expect("write");
        let start = Instant::now();
        bag.checkpoint().expect("checkpoint");
        checkpoints.push(start.elapsed());
    }
    bag.finish().expect("finish");
    let trials = runs.len() * exp.trials;
    println!("write bag: {trials} trials, {:.1} MB: median {:.3} s", bytes as f64 / 1e6, median(writes).as_secs_f64());
    println!("read bag into trials.csv (analyze): median {:.3} s", median(reads).as_secs_f64());
    println!(
        "checkpoint after one trial (MCAP tail + metadata.yaml): median {:.0} µs",
        median(checkpoints).as_secs_f64() * 1e6
    );
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&ck_dir);
}
