use anyhow::Context as _;
use interactive_inference::fit::{
    recover, stats, truth_range, Cohort, FitParam, FitSpec, LikelihoodMethod, RecoveryRow,
};
use interactive_inference::maze::Seat;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Experiment config the participants are simulated with.
    #[arg(long)]
    config: PathBuf,
    /// The seat of the simulated participants (white or grey).
    #[arg(long, value_parser = super::parse_seat)]
    seat: Seat,
    /// Parameters drawn and fitted (comma-separated: alpha, beta, lambda, eta).
    #[arg(long, default_value = "alpha", value_delimiter = ',')]
    params: Vec<String>,
    /// Simulated participants.
    #[arg(long, default_value_t = 100)]
    participants: usize,
    /// Range of the true values, `PARAM=LO:HI` (repeatable; default: the middle half of the
    /// parameter's search range on its scale).
    #[arg(long = "range", value_name = "PARAM=LO:HI")]
    ranges: Vec<String>,
    #[command(flatten)]
    filter: super::fit::FilterArgs,
    /// The agent that plays the simulated participants: `particle-filter` for the reference
    /// agent, `mean-field` for the mean-field agent [default: the one --likelihood fits].
    #[arg(long, value_parser = super::fit::parse_method)]
    participants_agent: Option<LikelihoodMethod>,
    /// Where recovery.csv, recovery.json and the figures go.
    #[arg(long)]
    out: PathBuf,
    /// Replace the files of an earlier run in --out.
    #[arg(long)]
    force: bool,
}

fn parse_range(s: &str, params: &[FitParam]) -> anyhow::Result<(FitParam, (f64, f64))> {
    let bad =
        || format!("--range {s:?}: expected PARAM=LO:HI with a fitted parameter and LO < HI inside its search range");
    let (name, span) = s.split_once('=').with_context(bad)?;
    let p = FitParam::from_name(name).filter(|p| params.contains(p)).with_context(bad)?;
    let (lo, hi) = span.split_once(':').with_context(bad)?;
    let (lo, hi): (f64, f64) = (lo.parse().ok().with_context(bad)?, hi.parse().ok().with_context(bad)?);
    let (min, max) = p.range();
    if !(min <= lo && lo < hi && hi <= max) {
        anyhow::bail!("{}; {}'s search range is {min}..{max}", bad(), p.name());
    }
    Ok((p, (lo, hi)))
}

fn csv(rows: &[RecoveryRow]) -> String {
    let mut out =
        String::from("participant,session_seed,param,true,estimate,ci95_lo,ci95_hi,covered,n_moves,log_likelihood\n");
    for r in rows {
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{}",
            r.participant,
            r.session_seed,
            r.param.name(),
            r.truth,
            r.estimate,
            r.ci95.0,
            r.ci95.1,
            r.covered(),
            r.n_moves,
            r.log_likelihood
        );
    }
    out
}

pub fn run(a: Args) -> anyhow::Result<ExitCode> {
    let params = super::fit::parse_params(&a.params)?;
    if params.is_empty() || params.contains(&FitParam::Lapse) {
        anyhow::bail!("--params: give alpha, beta, lambda or eta (simulated participants have no lapse)");
    }
    let (settings, grid) = a.filter.settings(super::fit::STUDY_DEFAULTS)?;
    super::fit::refuse_to_overwrite(&a.out, &["recovery.csv", "recovery.json"], a.force)?;
    if a.participants < 3 {
        anyhow::bail!("--participants {}: at least 3 (a correlation needs them)", a.participants);
    }
    let given: Vec<(FitParam, (f64, f64))> =
        a.ranges.iter().map(|r| parse_range(r, &params)).collect::<Result<_, _>>()?;
    let ranges: Vec<(FitParam, (f64, f64))> =
        params.iter().map(|&p| (p, truth_range(p, given.iter().find(|g| g.0 == p).map(|g| g.1)))).collect();
    let cfg = interactive_inference::config::load(&a.config)?;
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let spec = FitSpec { params: params.clone(), grid_points: grid, settings };
    let started = Instant::now();
    let agent = a.participants_agent.unwrap_or(settings.method);
    let cohort = Cohort { participants: a.participants, seed: settings.seed, agent };
    let rows = recover(&cfg.experiment, a.seat, &ranges, &cohort, &spec, |j| {
        log::info!("participant {j} of {} fitted ({:.0} s)", a.participants, started.elapsed().as_secs_f64());
    })?;
    let seconds = started.elapsed().as_secs_f64();
    std::fs::write(a.out.join("recovery.csv"), csv(&rows)).context("writing recovery.csv")?;
    let mut summary = serde_json::Map::new();
    for &(p, (lo, hi)) in &ranges {
        let s = stats(&rows, p);
        summary.insert(
            p.name().into(),
            serde_json::json!({
                "true_range": [lo, hi], "scale": format!("{:?}", p.scale()).to_lowercase(), "n": s.n,
                "correlation": s.correlation, "bias": s.bias, "rmse": s.rmse, "coverage": s.coverage,
            }),
        );
        outln!(
            "{}: r = {:.3}, bias {:+.3}, rmse {:.3} ({:?} scale), 95% coverage {:.1}% of {}",
            p.name(),
            s.correlation,
            s.bias,
            s.rmse,
            p.scale(),
            100.0 * s.coverage,
            s.n
        )?;
    }
    let report = serde_json::json!({
        "seat": a.seat.name(), "participants": a.participants, "seed": settings.seed, "params": summary,
        "participants_agent": agent.name(),
        "fit": {
            "likelihood": settings.method.name(), "particles": settings.particles, "islands": settings.islands,
            "grid_points": grid, "lapse": settings.lapse,
        },
        "seconds": seconds, "config": cfg.experiment, "crate_version": env!("CARGO_PKG_VERSION"),
    });
    std::fs::write(a.out.join("recovery.json"), serde_json::to_string_pretty(&report)? + "\n")
        .context("writing recovery.json")?;
    interactive_inference::plot::recovery_figures(&rows, &params, &a.out)?;
    outln!("{} participants in {seconds:.1} s -> {}", a.participants, a.out.display())?;
    Ok(ExitCode::SUCCESS)
}
