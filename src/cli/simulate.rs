use anyhow::Context as _;
use indicatif::{ProgressBar, ProgressStyle};
use interactive_inference::analysis::{first_step, signalling_sweep, SweepRow, SWEEP_GRID};
use interactive_inference::analysis::{plan_classes, trial_metrics};
use interactive_inference::batch::run_batch;
use interactive_inference::config::{ExperimentConfig, ParamTree};
use interactive_inference::dyad::{Experiment, TrialRecord};
use interactive_inference::engine::PolicyFilter;
use interactive_inference::maze::{planning_library, policy_table};
use interactive_inference::maze::{Role, Seat};
use interactive_inference::output::provenance::Provenance;
use interactive_inference::output::run_files::prepare_run_dir;
use interactive_inference::output::{steps_jsonl, trials_csv};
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
    /// When the bag's simulated clock starts, in Unix seconds (default: now). Give a fixed one
    /// to compare bags byte for byte.
    #[arg(long, requires = "bag", value_parser = parse_bag_start)]
    bag_start: Option<f64>,
    /// Compression of the bag's MCAP chunks.
    #[arg(long, requires = "bag", value_enum, default_value = "none")]
    bag_compression: BagCompression,
    /// The ROS 2 release whose rosbag2 reads the bag: humble (metadata version 5, QoS with
    /// enum numbers) or jazzy (version 9, with type hashes).
    #[arg(long, requires = "bag", default_value = "jazzy")]
    ros_distro: interactive_inference::bag::RosDistro,
    /// Clear what an earlier run wrote into --out (and --bag) first; without it, a non-empty
    /// directory is refused.
    #[arg(long)]
    force: bool,
}

pub fn run(a: Args) -> anyhow::Result<ExitCode> {
    let cfg = load_config(&a)?;
    if let Some(n) = a.threads {
        if !(1..=MAX_THREADS).contains(&n) {
            anyhow::bail!("--threads {n}: expected 1..={MAX_THREADS}");
        }
        rayon::ThreadPoolBuilder::new().num_threads(n).build_global().context("setting up threads")?;
    }
    let exp = &cfg.experiment;
    check_memory(exp.runs * exp.trials, a.steps, a.bag.is_some(), available_memory())?;
    prepare_run_dir(&a.out, a.force).map_err(anyhow::Error::msg)?;
    if let Some(bag) = a.bag.as_ref().filter(|b| b.exists()) {
        prepare_run_dir(bag, a.force).map_err(|e| anyhow::anyhow!("--bag {e}"))?;
    }
    let start = std::time::Instant::now();
    let batch = run_simulation(exp, a.steps, a.bag.is_some())?;
    let elapsed = start.elapsed();
    if let Some(dir) = &a.bag {
        let custom = Provenance::of(&cfg).bag_custom_data(None).context("config to YAML")?;
        let options =
            interactive_inference::bag::BagOptions { layout: a.bag_compression.layout(), distro: a.ros_distro };
        let mut bag = interactive_inference::bag::BagWriter::create_with(dir, custom, options)?;
        let start_ns = match a.bag_start {
            Some(s) => (s * 1e9) as u64,
            None => std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map(|d| d.as_millis() as u64 * 1_000_000)
                .unwrap_or_default(),
        };
        interactive_inference::bag::write_runs(&mut bag, &cfg, &batch.records, &batch.plan_ids, start_ns)?;
        bag.finish()?;
        log::info!("bag written to {}", dir.display());
    }
    write_outputs(&a, &cfg, &batch)?;
    log::info!(
        "{}: {} runs x {} trials in {:.2} s -> {}",
        exp.name,
        exp.runs,
        exp.trials,
        elapsed.as_secs_f64(),
        a.out.display()
    );
    Ok(ExitCode::SUCCESS)
}

/// Most worker threads (the batch is CPU-bound: more than the cores only costs memory).
const MAX_THREADS: usize = 256;

/// Memory a batch holds per trial until it is written: a `trials.csv` row, its `steps.jsonl`
/// lines, its records for the bag (measured on Sim 2: 0.3, 21 and about 30 KB).
const ROW_BYTES: u64 = 1_000;
const STEPS_BYTES: u64 = 30_000;
const RECORD_BYTES: u64 = 50_000;

/// Refuses a batch whose outputs would not fit in half the available memory.
/// `--bag-compression`.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
enum BagCompression {
    /// Chunks stored as they are (rosbag2's default).
    None,
    /// zstd-compressed chunks.
    Zstd,
    /// lz4-compressed chunks (LZ4 frames).
    Lz4,
}

impl BagCompression {
    fn layout(self) -> interactive_inference::bag::Layout {
        use interactive_inference::bag::{Compression, Layout};
        match self {
            Self::None => Layout::Chunked(Compression::None),
            Self::Zstd => Layout::Chunked(Compression::Zstd),
            Self::Lz4 => Layout::Chunked(Compression::Lz4),
        }
    }
}

/// `--bag-start`: Unix seconds from 0 to year 2500 (a bag's times are u64 nanoseconds).
fn parse_bag_start(text: &str) -> Result<f64, String> {
    text.parse::<f64>()
        .ok()
        .filter(|s| s.is_finite() && (0.0..=16_725_225_600.0).contains(s))
        .ok_or_else(|| format!("{text:?}: expected Unix seconds from 0 to 16725225600 (year 2500)"))
}

fn check_memory(trials: usize, steps: bool, bag: bool, available: u64) -> anyhow::Result<()> {
    let per_trial = ROW_BYTES + if steps { STEPS_BYTES } else { 0 } + if bag { RECORD_BYTES } else { 0 };
    let needed = per_trial.saturating_mul(trials as u64);
    if needed > available / 2 {
        anyhow::bail!(
            "{trials} trials{}{} would hold about {:.1} GB in memory, more than half of the {:.1} GB available: \
             run fewer runs or trials per batch (further batches with other seeds)",
            if steps { " with --steps" } else { "" },
            if bag { " and --bag" } else { "" },
            needed as f64 / 1e9,
            available as f64 / 1e9
        );
    }
    Ok(())
}

/// `MemAvailable` of /proc/meminfo; 8 GB where it cannot be read.
fn available_memory() -> u64 {
    let from_meminfo = std::fs::read_to_string("/proc/meminfo").ok().and_then(|t| {
        let line = t.lines().find(|l| l.starts_with("MemAvailable:"))?;
        line.split_whitespace().nth(1)?.parse::<u64>().ok().map(|kb| kb * 1024)
    });
    from_meminfo.unwrap_or(8_000_000_000)
}

/// The config with `--runs`, `--trials` and `--seed` merged in before it is parsed.
fn load_config(a: &Args) -> anyhow::Result<ExperimentConfig> {
    let mut tree = ParamTree::load(&a.config)?;
    let overrides = [("runs", a.runs.map(|n| n.to_string())), ("trials", a.trials.map(|n| n.to_string()))];
    for (name, value) in overrides.into_iter().chain([("seed", a.seed.map(|s| s.to_string()))]) {
        if let Some(value) = value {
            tree.set(name, &value, format!("--{name} {value}"))?;
        }
    }
    Ok(tree.experiment()?)
}

/// A batch's outputs, in run order.
struct Batch {
    csv: String,
    steps: Option<String>,
    /// The runs' records, for the bag.
    records: Vec<(usize, Vec<TrialRecord>)>,
    /// Plan numbers of each seat's policy table.
    plan_ids: Vec<Vec<u16>>,
}

fn run_simulation(exp: &Experiment, with_steps: bool, keep_records: bool) -> anyhow::Result<Batch> {
    let classes = [plan_classes(exp, Seat::White), plan_classes(exp, Seat::Grey)];
    let library = planning_library(&exp.plans, exp.variant.policy_filter == PolicyFilter::RecedingHorizon);
    let tables = exp.seats().iter().map(|&s| policy_table(&library, s)).collect::<Result<Vec<_>, _>>()?;
    let bar = ProgressBar::new(exp.runs as u64);
    bar.set_style(
        ProgressStyle::with_template("{prefix} [{bar:40}] {pos}/{len} runs ({elapsed}, eta {eta})")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_prefix(exp.name.clone());
    let results = run_batch(
        exp,
        |run, records| {
            let rows: String =
                records.iter().map(|r| trials_csv::row_line(&trial_metrics(exp, run, r, &classes))).collect();
            let steps = with_steps.then(|| steps_jsonl::lines(run, records, &tables));
            (rows, steps, keep_records.then(|| records.to_vec()))
        },
        || bar.inc(1),
    )?;
    bar.finish_and_clear();
    let mut batch = Batch {
        csv: trials_csv::header_line(),
        steps: with_steps.then(String::new),
        records: Vec::new(),
        plan_ids: tables.iter().map(|t| (0..t.len()).map(|k| t.id(k)).collect()).collect(),
    };
    for (run, (rows, steps, records)) in results.into_iter().enumerate() {
        batch.csv.push_str(&rows);
        if let (Some(all), Some(st)) = (batch.steps.as_mut(), steps) {
            all.push_str(&st?);
        }
        if let Some(r) = records {
            batch.records.push((run + 1, r));
        }
    }
    Ok(batch)
}

/// trials.csv, steps.jsonl, the first-step values, the leader's sweep and manifest.json.
fn write_outputs(a: &Args, cfg: &ExperimentConfig, batch: &Batch) -> anyhow::Result<()> {
    let exp = &cfg.experiment;
    let write = |name: &str, text: &str| {
        let path = a.out.join(name);
        std::fs::write(&path, text).with_context(|| format!("writing {}", path.display()))
    };
    write("trials.csv", &batch.csv)?;
    let mut files = vec!["trials.csv", "first_step_values.csv"];
    if let Some(steps) = &batch.steps {
        write("steps.jsonl", steps)?;
        files.push("steps.jsonl");
    }
    write("first_step_values.csv", &first_step_csv(exp)?)?;
    if let Some(seat) = exp.seats().iter().copied().find(|&s| exp.agent(s).role == Role::Leader) {
        write("signalling_sweep.csv", &sweep_csv(exp, seat)?)?;
        files.push("signalling_sweep.csv");
    }
    files.push("manifest.json");
    let command: Vec<String> = std::env::args().collect();
    write("manifest.json", &Provenance::of(cfg).manifest_json(&command, &files)?)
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
    let mut s = format!("{}\n", SweepRow::CSV_HEADER);
    for r in signalling_sweep(exp, seat, &SWEEP_GRID)? {
        let _ = writeln!(s, "{}", r.csv_line());
    }
    Ok(s)
}
