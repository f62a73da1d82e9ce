use anyhow::Context as _;
use interactive_inference::dyad::Experiment;
use interactive_inference::fit::{fit, FilterSettings, FitParam, FitSpec, SeatRecord};
use interactive_inference::interface::boundary::Session;
use interactive_inference::maze::{ModelVariant, Seat};
use interactive_inference::output::fit_files::{fit_json, moves_csv, FitContext};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Bag directories (metadata.yaml + .mcap) or bare .mcap files written by this package:
    /// one session, or its attempts in order (a resumed study block: `attempt_1/bag
    /// attempt_2/bag`); a trial counts from the bag that holds its outcome.
    #[arg(required = true)]
    bags: Vec<PathBuf>,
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

pub(super) fn parse_seat(s: &str) -> Result<Seat, String> {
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

pub(super) fn parse_params(names: &[String]) -> anyhow::Result<Vec<FitParam>> {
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

/// The filter's settings, checked.
pub(super) fn settings(
    particles: usize,
    islands: usize,
    lapse: f64,
    grid: usize,
    seed: u64,
) -> anyhow::Result<FilterSettings> {
    if islands < 2 {
        anyhow::bail!("--islands {islands}: at least 2 (their spread is the standard error)");
    }
    if particles < islands || !particles.is_multiple_of(islands) {
        anyhow::bail!("--particles {particles}: expected a positive multiple of --islands {islands}");
    }
    if !(0.0..1.0).contains(&lapse) {
        anyhow::bail!("--lapse {lapse}: expected a rate in [0, 1)");
    }
    if grid < 3 {
        anyhow::bail!("--grid {grid}: at least 3 points");
    }
    Ok(FilterSettings { particles, islands, seed, lapse })
}

/// The experiment of `bags` (the same in each) and `seat`'s record over all of them.
pub(super) fn read_record(bags: &[PathBuf], seat: Seat) -> anyhow::Result<(Experiment, SeatRecord)> {
    let mut experiment: Option<Experiment> = None;
    let mut trials = Vec::new();
    for bag in bags {
        let recorded = interactive_inference::bag::read_messages(bag)?;
        let exp = recorded.experiment.with_context(|| format!("{}: a fit needs the experiment", bag.display()))?;
        if let Some(first) = &experiment {
            if *first != exp {
                anyhow::bail!("{}: another experiment than {}'s", bag.display(), bags[0].display());
            }
        }
        trials.extend(interactive_inference::bag::seat_trials(&recorded.messages, seat, &Session::of(&exp)));
        experiment.get_or_insert(exp);
    }
    let exp = experiment.context("no bag given")?;
    Ok((exp, SeatRecord::new(seat, trials)))
}

pub fn run(a: Args) -> anyhow::Result<ExitCode> {
    let settings = settings(a.particles, a.islands, a.lapse, a.grid, a.seed)?;
    let params = parse_params(&a.params)?;
    let (mut exp, record) = read_record(&a.bags, a.seat)?;
    exp.variant = with_switches(exp.variant, &a.variants)?;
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
        bag: &a.bags.iter().map(|b| b.display().to_string()).collect::<Vec<_>>().join(" "),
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
