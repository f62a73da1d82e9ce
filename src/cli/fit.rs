use anyhow::Context as _;
use interactive_inference::dyad::Experiment;
use interactive_inference::fit::{fit, FilterSettings, FitParam, FitSpec, LikelihoodMethod, SeatRecord};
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
    #[arg(long, value_parser = super::parse_seat)]
    seat: Seat,
    /// Parameters estimated (comma-separated: alpha, beta, lambda, eta, lapse), or `none` for
    /// the likelihood at the config's values.
    #[arg(long, default_value = "alpha", value_delimiter = ',')]
    params: Vec<String>,
    /// A model variant switch for the fitted agent, as in a config's `variant:` (repeatable),
    /// e.g. `efe=risk_only` or `a3=uniform`.
    #[arg(long = "variant", value_name = "KEY=VALUE")]
    variants: Vec<String>,
    #[command(flatten)]
    filter: FilterArgs,
    /// Where fit.json and moves.csv go.
    #[arg(long)]
    out: PathBuf,
    /// Replace a fit.json and moves.csv already in --out (without it they are kept and the fit
    /// refused).
    #[arg(long)]
    force: bool,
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

/// Refuses to write over `files` of an earlier run in `dir` unless `force`.
pub(super) fn refuse_to_overwrite(dir: &std::path::Path, files: &[&str], force: bool) -> anyhow::Result<()> {
    if force {
        return Ok(());
    }
    if let Some(f) = files.iter().map(|f| dir.join(f)).find(|p| p.exists()) {
        anyhow::bail!("{} exists: give another --out, or --force to replace it", f.display());
    }
    Ok(())
}

/// How each likelihood is estimated and each parameter searched (shared by `fit`,
/// `fit-compare` and `fit-recovery`; each has its own defaults, as its help says).
#[derive(Debug, clap::Args)]
pub(super) struct FilterArgs {
    /// Particles of the likelihood's filter, a multiple of --islands [default: 64 for fit, 32
    /// for fit-compare and fit-recovery].
    #[arg(long)]
    particles: Option<usize>,
    /// Independent islands of particles; their spread is the standard error [default: 8 for
    /// fit, 4 for fit-compare and fit-recovery].
    #[arg(long)]
    islands: Option<usize>,
    /// Lapse rate: a move is the model's with probability 1 − lapse, uniform otherwise.
    #[arg(long, default_value_t = 0.01)]
    lapse: f64,
    /// Grid points per parameter [default: 25 for fit, 17 for fit-compare and fit-recovery].
    #[arg(long)]
    grid: Option<usize>,
    /// Seed of the filter's draws (fit-recovery: also of the true values and the sessions,
    /// participant j simulated with seed + j).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// How the likelihood treats the agent's private draws: `particle-filter` (the reference
    /// agent, decision 0025) or `mean-field` (the deterministic mean-field agent, decision
    /// 0029; --particles, --islands and the filter seed are then unused).
    #[arg(long, default_value = "particle-filter", value_parser = parse_method)]
    likelihood: LikelihoodMethod,
}

pub(super) fn parse_method(s: &str) -> Result<LikelihoodMethod, String> {
    [LikelihoodMethod::ParticleFilter, LikelihoodMethod::MeanField]
        .into_iter()
        .find(|m| m.name() == s)
        .ok_or_else(|| format!("{s:?}: expected particle-filter or mean-field"))
}

/// Limits on the filter's size and the grid: beyond them a fit would exhaust the memory or
/// run for days.
const MAX_PARTICLES: usize = 4096;
const MAX_ISLANDS: usize = 256;
const MAX_GRID: usize = 1001;

/// The defaults of `fit` (particles, islands, grid points).
pub(super) const FIT_DEFAULTS: (usize, usize, usize) = (64, 8, 25);
/// The defaults of `fit-compare` and `fit-recovery`, which fit many times.
pub(super) const STUDY_DEFAULTS: (usize, usize, usize) = (32, 4, 17);

impl FilterArgs {
    /// The filter's settings and the grid points, checked, with `defaults` where not given.
    pub(super) fn settings(&self, defaults: (usize, usize, usize)) -> anyhow::Result<(FilterSettings, usize)> {
        let (particles, islands, grid) =
            (self.particles.unwrap_or(defaults.0), self.islands.unwrap_or(defaults.1), self.grid.unwrap_or(defaults.2));
        if !(2..=MAX_ISLANDS).contains(&islands) {
            anyhow::bail!("--islands {islands}: 2 to {MAX_ISLANDS} (their spread is the standard error)");
        }
        if particles > MAX_PARTICLES {
            anyhow::bail!("--particles {particles}: at most {MAX_PARTICLES} (each holds an agent's model)");
        }
        if grid > MAX_GRID {
            anyhow::bail!("--grid {grid}: at most {MAX_GRID} points");
        }
        if particles < islands || !particles.is_multiple_of(islands) {
            anyhow::bail!("--particles {particles}: expected a positive multiple of --islands {islands}");
        }
        if !(0.0..1.0).contains(&self.lapse) {
            anyhow::bail!("--lapse {}: expected a rate in [0, 1)", self.lapse);
        }
        if grid < 3 {
            anyhow::bail!("--grid {grid}: at least 3 points");
        }
        Ok((FilterSettings { particles, islands, seed: self.seed, lapse: self.lapse, method: self.likelihood }, grid))
    }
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
    let (settings, grid) = a.filter.settings(FIT_DEFAULTS)?;
    refuse_to_overwrite(&a.out, &["fit.json", "moves.csv"], a.force)?;
    let params = parse_params(&a.params)?;
    let (mut exp, record) = read_record(&a.bags, a.seat)?;
    exp.variant = with_switches(exp.variant, &a.variants)?;
    if record.left_out > 0 {
        log::warn!("{} recorded trials left out (after a missing or incomplete trial)", record.left_out);
    }
    let spec = FitSpec { params, grid_points: grid, settings };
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
        grid_points: grid,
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
