use anyhow::Context as _;
use interactive_inference::analysis::{run_summaries, summarize};
use interactive_inference::output::{summary_csv, trials_csv};
use std::path::Path;
use std::process::ExitCode;

pub fn run(dir: &Path) -> anyhow::Result<ExitCode> {
    let path = dir.join("trials.csv");
    let text = std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    let rows = trials_csv::parse(&text, &path.display().to_string()).map_err(anyhow::Error::msg)?;
    let per_trial = summarize(&rows);
    let per_run = run_summaries(&rows);
    let out = dir.join("summary.csv");
    std::fs::write(&out, summary_csv::csv(&per_trial)).with_context(|| format!("writing {}", out.display()))?;
    out!("{}", summary_csv::table(&per_trial, &per_run))?;
    outln!("wrote {}", out.display())?;
    Ok(ExitCode::SUCCESS)
}
