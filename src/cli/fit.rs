use anyhow::Context as _;
use interactive_inference::fit::{fit, FilterSettings, FitParam, FitSpec};
use interactive_inference::interface::boundary::Session;
use interactive_inference::maze::{ModelVariant, Seat};
use interactive_inference::output::fit_files::{fit_json, moves_csv, FitContext};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Bag directory (metadata.yaml + .mcap) or a bare .mcap file written by this package.
    bag: PathBuf,
    /// The seat whose recorded moves are fitted (white or grey).
    #[arg(long, value_parser = parse_seat)]
    seat: Seat,
    /// Parameters estimated (comma-separated: alpha, beta, lambda, eta, lapse), or `none` for
    /// the likelihood at the config's values.
    #[arg(long, default_value = "alpha", value_delimiter = ',')]
    params: Vec<String>,
    /// A model variant switch for the fitted agent, as in a config's `variant:` (repeatable),
    /// e.g. `efe=risk_only` or `a3=uniform`.
    #[arg(long = "variant", value_name = "KEY=VALUE")]
    variants: Vec<String>,
    /// Particles of the likelihood's filter (a multiple of --islands).
    #[arg(long, default_value_t = 64)]
    particles: usize,
    /// Independent islands of particles; their spread is the standard error.
    #[arg(long, default_value_t = 8)]
    islands: usize,
    /// Lapse rate: a move is the model's with probability 1 − lapse, uniform otherwise.
    #[arg(long, default_value_t = 0.01)]
    lapse: f64,
    /// Grid points per parameter.
    #[arg(long, default_value_t = 25)]
    grid: usize,
    /// Seed of the filter's draws.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Where fit.json and moves.csv go.
    #[arg(long)]
    out: PathBuf,
}

fn parse_seat(s: &str) -> Result<Seat, String> {
    Seat::BOTH.into_iter().find(|seat| seat.name() == s).ok_or_else(|| format!("seat {s:?}: expected white or grey"))
}

/// The variant with `KEY=VALUE` switches applied; an unknown key or value is an error naming it.
fn with_switches(variant: ModelVariant, switches: &[String]) -> anyhow::Result<ModelVariant> {
    let mut value = serde_json::to_value(variant)?;
    for s in switches {
        let (key, v) = s.split_once('=').with_context(|| format!("--variant {s:?}: expected KEY=VALUE"))?;
        value[key] = serde_json::Value::String(v.to_string());
        serde_json::from_value::<ModelVariant>(value.clone()).map_err(|e| anyhow::anyhow!("--variant {s:?}: {e}"))?;
    }
    Ok(serde_json::from_value(value)?)
}

fn parse_params(names: &[String]) -> anyhow::Result<Vec<FitParam>> {
    if names == ["none"] {
        return Ok(Vec::new());
    }
    let mut params = Vec::new();
    for n in names {
        let p = FitParam::from_name(n).with_context(|| {
            let known: Vec<&str> = FitParam::ALL.iter().map(|p| p.name()).collect();
            format!("--params {n:?}: expected {} or none", known.join(", "))
        })?;
        if params.contains(&p) {
            anyhow::bail!("--params: {n} is given twice");
        }
        params.push(p);
    }
    Ok(params)
}

fn check_settings(a: &Args) -> anyhow::Result<FilterSettings> {
    if a.islands < 2 {
        anyhow::bail!("--islands {}: at least 2 (their spread is the standard error)", a.islands);
    }
    if a.particles < a.islands || !a.particles.is_multiple_of(a.islands) {
        anyhow::bail!("--particles {}: expected a positive multiple of --islands {}", a.particles, a.islands);
    }
    if !(0.0..1.0).contains(&a.lapse) {
        anyhow::bail!("--lapse {}: expected a rate in [0, 1)", a.lapse);
    }
    if a.grid < 3 {
        anyhow::bail!("--grid {}: at least 3 points", a.grid);
    }
    Ok(FilterSettings { particles: a.particles, islands: a.islands, seed: a.seed, lapse: a.lapse })
}

pub fn run(a: Args) -> anyhow::Result<ExitCode> {
    let settings = check_settings(&a)?;
    let params = parse_params(&a.params)?;
    let recorded = interactive_inference::bag::read_messages(&a.bag)?;
    let mut exp = recorded.experiment.with_context(|| format!("{}: the fit needs the experiment", a.bag.display()))?;
    exp.variant = with_switches(exp.variant, &a.variants)?;
    let record = interactive_inference::bag::seat_record(&recorded.messages, a.seat, &Session::of(&exp));
    if record.left_out > 0 {
        log::warn!("{} recorded trials left out (after a missing or incomplete trial)", record.left_out);
    }
    let spec = FitSpec { params, grid_points: a.grid, settings };
    let fitted = fit(&exp, &record, &spec)?;
    let recorded_exp = exp.clone();
    let mut final_settings = settings;
    for e in &fitted.estimates {
        e.param.set(&mut exp, a.seat, &mut final_settings, e.estimate);
    }
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let context = FitContext {
        bag: &a.bag.display().to_string(),
        exp: &exp,
        recorded: &recorded_exp,
        seat: a.seat,
        settings: &final_settings,
        grid_points: a.grid,
        trials: (record.trials.len(), record.left_out),
    };
    let json = serde_json::to_string_pretty(&fit_json(&fitted, &context))?;
    std::fs::write(a.out.join("fit.json"), json + "\n").context("writing fit.json")?;
    std::fs::write(a.out.join("moves.csv"), moves_csv(&fitted.best.moves)).context("writing moves.csv")?;
    for e in &fitted.estimates {
        outln!("{} = {:.4} (95% {:.4} .. {:.4})", e.param.name(), e.estimate, e.ci95.0, e.ci95.1)?;
    }
    outln!(
        "{}: {} moves, log-likelihood {:.3} ± {:.3}, AIC {:.2}, BIC {:.2} -> {}",
        a.seat.name(),
        fitted.n_moves,
        fitted.best.log_likelihood,
        fitted.best.std_error,
        fitted.aic,
        fitted.bic,
        a.out.display()
    )?;
    Ok(ExitCode::SUCCESS)
}
