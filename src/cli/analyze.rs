use anyhow::Context as _;
use interactive_inference::analysis::{run_summaries, summarize};
use interactive_inference::output::{summary_csv, trials_csv};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Bag directory (metadata.yaml + .mcap).
    bag: PathBuf,
    /// Where trials.csv, outcomes.csv and summary.csv go (default: BAG/analysis).
    #[arg(long)]
    out: Option<PathBuf>,
}

pub fn run(a: Args) -> anyhow::Result<ExitCode> {
    let contents = interactive_inference::bag::read_bag(&a.bag)?;
    for w in &contents.warnings {
        log::warn!("{w}");
    }
    if contents.rejected > 0 {
        log::warn!("{} messages could not be used (malformed or out of range; not counted)", contents.rejected);
    }
    let out = a.out.unwrap_or_else(|| a.bag.join("analysis"));
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    let rows = trials_csv::parse(&contents.trials_csv, "bag").map_err(anyhow::Error::msg)?;
    let per_trial = summarize(&rows);
    for (name, text) in [("trials.csv", contents.trials_csv.as_str()), ("outcomes.csv", contents.outcomes_csv.as_str())]
    {
        std::fs::write(out.join(name), text).with_context(|| format!("writing {}", out.display()))?;
    }
    std::fs::write(out.join("summary.csv"), summary_csv::csv(&per_trial)).context("writing summary.csv")?;
    out!("{}", summary_csv::table(&per_trial, &run_summaries(&rows)))?;
    outln!("{}: {} trials -> {}", contents.experiment.name, rows.len(), out.display())?;
    Ok(ExitCode::SUCCESS)
}
