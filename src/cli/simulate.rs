use anyhow::Context as _;
use indicatif::{ProgressBar, ProgressStyle};
use interactive_inference::analysis::{first_step, signalling_sweep, SWEEP_GRID};
use interactive_inference::batch::run_batch;
use interactive_inference::config;
use interactive_inference::maze::policies::policy_table;
use interactive_inference::maze::{Role, Seat};
use interactive_inference::metrics::{plan_classes, trial_metrics};
use interactive_inference::output::{manifest, steps_jsonl, trials_csv};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Experiment config (ROS 2 parameter-file shape), e.g. config/sim1_leaderless.yaml.
    #[arg(long)]
    config: PathBuf,
    /// Number of runs (repetitions); default from the config.
    #[arg(long)]
    runs: Option<usize>,
    /// Trials per run; default from the config.
    #[arg(long)]
    trials: Option<usize>,
    /// Base seed; default from the config.
    #[arg(long)]
    seed: Option<u64>,
    /// Output directory (created if missing).
    #[arg(long)]
    out: PathBuf,
    /// Also write steps.jsonl with every step of every agent.
    #[arg(long)]
    steps: bool,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// Also write the run as a rosbag2 bag (MCAP + metadata.yaml) into this directory, with
    /// the messages the ROS 2 nodes would carry, on a simulated clock.
    #[arg(long)]
    bag: Option<PathBuf>,
}

pub fn run(a: Args) -> anyhow::Result<ExitCode> {
    let mut cfg = config::load(&a.config)?;
    if let Some(t) = a.trials {
        cfg.raw.trials = t;
        cfg.experiment = config::validate(&cfg.file, &cfg.raw)?;
    }
    if let Some(n) = a.runs {
        if n == 0 {
            anyhow::bail!("--runs must be at least 1");
        }
        cfg.raw.runs = n;
    }
    if let Some(s) = a.seed {
        cfg.raw.seed = s;
    }
    if let Some(n) = a.threads {
        rayon::ThreadPoolBuilder::new().num_threads(n).build_global().context("setting up threads")?;
    }
    let (exp, runs, seed) = (&cfg.experiment, cfg.raw.runs, cfg.raw.seed);
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let classes = [plan_classes(exp, Seat::White), plan_classes(exp, Seat::Grey)];
    let library = interactive_inference::maze::policies::planning_library(
        &exp.plans,
        exp.variant.policy_filter == interactive_inference::engine::PolicyFilter::RecedingHorizon,
    );
    let tables = [policy_table(&library, Seat::White)?, policy_table(&library, Seat::Grey)?];
    let bar = ProgressBar::new(runs as u64);
    bar.set_style(
        ProgressStyle::with_template("{prefix} [{bar:40}] {pos}/{len} runs ({elapsed}, eta {eta})")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_prefix(exp.name.clone());
    let start = std::time::Instant::now();
    let results = run_batch(
        exp,
        seed,
        runs,
        |run, records| {
            let rows: String =
                records.iter().map(|r| trials_csv::row_line(&trial_metrics(exp, run, r, &classes))).collect();
            let steps = a.steps.then(|| steps_jsonl::lines(run, records, [&tables[0], &tables[1]]));
            let kept = a.bag.is_some().then(|| records.to_vec());
            (rows, steps, kept)
        },
        || bar.inc(1),
    )?;
    bar.finish_and_clear();
    let elapsed = start.elapsed();
    let mut csv = trials_csv::header_line();
    let mut steps = String::new();
    let mut kept = Vec::new();
    for (run, (rows, st, records)) in results.into_iter().enumerate() {
        csv.push_str(&rows);
        if let Some(st) = st {
            steps.push_str(&st?);
        }
        if let Some(r) = records {
            kept.push((run + 1, r));
        }
    }
    if let Some(dir) = &a.bag {
        let mut custom = std::collections::BTreeMap::new();
        custom.insert("experiment".to_string(), exp.name.clone());
        custom.insert("seed".to_string(), seed.to_string());
        custom.insert("runs".to_string(), runs.to_string());
        custom.insert("crate_version".to_string(), env!("CARGO_PKG_VERSION").to_string());
        custom.insert("config".to_string(), serde_yaml::to_string(&cfg.raw).context("config to YAML")?);
        custom.insert("rng".to_string(), manifest::RNG_DESCRIPTION.to_string());
        let mut bag = interactive_inference::bag::BagWriter::create(dir, custom)?;
        let ids: Vec<Vec<u16>> = tables.iter().map(|t| (0..t.len()).map(|k| t.id(k)).collect()).collect();
        interactive_inference::bag::offline::write_runs(&mut bag, &cfg, &kept, [&ids[0], &ids[1]])?;
        bag.finish()?;
        log::info!("bag written to {}", dir.display());
    }
    let write = |name: &str, text: &str| {
        let path = a.out.join(name);
        std::fs::write(&path, text).with_context(|| format!("writing {}", path.display()))
    };
    write("trials.csv", &csv)?;
    let mut files = vec!["trials.csv", "first_step_values.csv"];
    if a.steps {
        write("steps.jsonl", &steps)?;
        files.push("steps.jsonl");
    }
    write("first_step_values.csv", &first_step_csv(exp)?)?;
    if let Some(seat) = Seat::BOTH.into_iter().find(|&s| exp.agent(s).role == Role::Leader) {
        write("signalling_sweep.csv", &sweep_csv(exp, seat)?)?;
        files.push("signalling_sweep.csv");
    }
    files.push("manifest.json");
    let command: Vec<String> = std::env::args().collect();
    write("manifest.json", &manifest::manifest_json(&cfg, &command, seed, runs, &files)?)?;
    log::info!(
        "{}: {runs} runs x {} trials in {:.2} s -> {}",
        exp.name,
        exp.trials,
        elapsed.as_secs_f64(),
        a.out.display()
    );
    Ok(ExitCode::SUCCESS)
}

/// Both agents' policy values at trial 1, step 1 (deterministic; the Fig. S1 / S5 bars).
fn first_step_csv(exp: &interactive_inference::dyad::Experiment) -> anyhow::Result<String> {
    let mut s = String::from("agent,policy,class,g,risk,ambiguity,pi\n");
    for seat in Seat::BOTH {
        let fs = first_step(exp, seat, None, None)?;
        for (i, &k) in fs.decision.allowed.iter().enumerate() {
            let v = fs.decision.values[i];
            let _ = writeln!(
                s,
                "{},{},{:?},{},{},{},{}",
                seat.name(),
                fs.plan_ids[k],
                fs.classes[k],
                v.g,
                v.risk,
                v.ambiguity,
                fs.decision.pi[i]
            );
        }
    }
    Ok(s)
}

/// The leader's signalling sweep (MODEL.md §13.2, Fig. 7B).
fn sweep_csv(exp: &interactive_inference::dyad::Experiment, seat: Seat) -> anyhow::Result<String> {
    let mut s =
        String::from("a,entropy_bits,softmax_long,posterior_long,best_long_g,best_short_g,best_plan,precision\n");
    for r in signalling_sweep(exp, seat, &SWEEP_GRID)? {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{}",
            r.a,
            r.entropy_bits,
            r.softmax_long,
            r.posterior_long,
            r.best_long_g,
            r.best_short_g,
            r.best_plan,
            r.precision
        );
    }
    Ok(s)
}
