use anyhow::Context as _;
use interactive_inference::fit::{compare, winner, FitSpec, ModelScore, MODELS};
use interactive_inference::maze::Seat;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Bags, one per participant (directories or bare .mcap files written by this package).
    #[arg(required = true)]
    bags: Vec<PathBuf>,
    /// The seat whose recorded moves are fitted (white or grey).
    #[arg(long, value_parser = super::parse_seat)]
    seat: Seat,
    /// Parameters each model estimates (as for `fit`).
    #[arg(long, default_value = "alpha", value_delimiter = ',')]
    params: Vec<String>,
    #[command(flatten)]
    filter: super::fit::FilterArgs,
    /// Where comparison.csv and comparison.md go.
    #[arg(long)]
    out: PathBuf,
    /// Replace the files of an earlier run in --out.
    #[arg(long)]
    force: bool,
}

fn csv_row(out: &mut String, bag: &str, s: &ModelScore, best: (bool, bool)) {
    let est: Vec<String> = s.estimates.iter().map(|(n, v)| format!("{n}={v:.6}")).collect();
    let _ = writeln!(
        out,
        "{bag},{},{},{},{:.6},{:.6},{:.6},{:.6},{},{},{}",
        s.model,
        s.k,
        s.n_moves,
        s.log_likelihood,
        s.std_error,
        s.aic,
        s.bic,
        est.join(";"),
        best.0,
        best.1
    );
}

pub fn run(a: Args) -> anyhow::Result<ExitCode> {
    let (settings, grid) = a.filter.settings(super::fit::STUDY_DEFAULTS)?;
    super::fit::refuse_to_overwrite(&a.out, &["comparison.csv", "comparison.md"], a.force)?;
    let params = super::fit::parse_params(&a.params)?;
    let spec = FitSpec { params, grid_points: grid, settings };
    let mut csv =
        String::from("bag,model,k,n_moves,log_likelihood,log_likelihood_se,aic,bic,estimates,best_aic,best_bic\n");
    let mut table = format!(
        "| bag | moves | {} | winner (BIC) | winner (AIC) |\n|---|---|{}---|---|\n",
        MODELS.join(" | "),
        "---|".repeat(MODELS.len())
    );
    for bag in &a.bags {
        let (exp, record) = super::fit::read_record(std::slice::from_ref(bag), a.seat)?;
        let scores = compare(&exp, &record, &spec).with_context(|| format!("fitting {}", bag.display()))?;
        let (by_aic, by_bic) = (winner(&scores, |s| s.aic), winner(&scores, |s| s.bic));
        let name = bag.display().to_string();
        for s in &scores {
            csv_row(&mut csv, &name, s, (by_aic == Some(s.model), by_bic == Some(s.model)));
        }
        let bics: Vec<String> = MODELS
            .iter()
            .map(|m| scores.iter().find(|s| s.model == *m).map_or("-".into(), |s| format!("{:.1}", s.bic)))
            .collect();
        let n = scores.first().map_or(0, |s| s.n_moves);
        let _ = writeln!(
            table,
            "| {name} | {n} | {} | {} | {} |",
            bics.join(" | "),
            by_bic.unwrap_or("-"),
            by_aic.unwrap_or("-")
        );
    }
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    std::fs::write(a.out.join("comparison.csv"), csv).context("writing comparison.csv")?;
    let md = format!("BIC of each model per participant (lower is better); seat {}.\n\n{table}", a.seat.name());
    std::fs::write(a.out.join("comparison.md"), &md).context("writing comparison.md")?;
    out!("{md}")?;
    Ok(ExitCode::SUCCESS)
}
