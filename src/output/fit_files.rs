//! The files of a fit (`fit --out DIR`): `fit.json` (estimates, intervals, criteria, the model
//! and how the likelihood was estimated) and `moves.csv` (one row per scored move).

use crate::dyad::Experiment;
use crate::fit::{FilterSettings, Fit, FitParam, LikelihoodMethod, MoveScore};
use crate::maze::{Context, Seat};
use serde_json::{json, Map, Value};

/// What `fit.json` says besides the fit itself.
pub struct FitContext<'a> {
    /// The bag, as given.
    pub bag: &'a str,
    /// The experiment fitted (the bag's, with the variant switches and estimates applied).
    pub exp: &'a Experiment,
    /// The bag's experiment with the variant switches (before the estimates).
    pub recorded: &'a Experiment,
    /// The seat.
    pub seat: Seat,
    /// The likelihood's settings (the lapse at its estimate when fitted).
    pub settings: &'a FilterSettings,
    /// Grid points per parameter.
    pub grid_points: usize,
    /// Trials scored, and recorded trials left out.
    pub trials: (usize, usize),
}

/// `fit.json`.
pub fn fit_json(fit: &Fit, c: &FitContext<'_>) -> Value {
    let mut params = Map::new();
    for e in &fit.estimates {
        let p = e.param;
        params.insert(
            p.name().into(),
            json!({
                "estimate": e.estimate,
                "ci95": [e.ci95.0, e.ci95.1],
                "ci95_open": [e.open.0, e.open.1],
                "scale": format!("{:?}", p.scale()).to_lowercase(),
                "range": [p.range().0, p.range().1],
                "profile": e.profile.iter().map(|(x, ll)| json!([x, ll])).collect::<Vec<_>>(),
            }),
        );
    }
    let fitted: Vec<FitParam> = fit.estimates.iter().map(|e| e.param).collect();
    let fixed: Map<String, Value> = FitParam::ALL
        .into_iter()
        .filter(|p| !fitted.contains(p))
        .map(|p| (p.name().to_string(), json!(p.value(c.exp, c.seat, c.settings))))
        .collect();
    json!({
        "seat": c.seat.name(),
        "role": format!("{:?}", c.exp.agent(c.seat).role).to_lowercase(),
        "bag": c.bag,
        "n_moves": fit.n_moves,
        "n_trials": c.trials.0,
        "trials_left_out": c.trials.1,
        "log_likelihood": fit.best.log_likelihood,
        "log_likelihood_se": fit.best.std_error,
        "params": params,
        "fixed": fixed,
        "ci95_method": fit.interval_method.describe(),
        "aic": fit.aic,
        "bic": fit.bic,
        "model": {
            "experiment": c.exp.name,
            "variant": c.exp.variant,
            "likelihood": match c.settings.method {
                LikelihoodMethod::ParticleFilter => {
                    "particle filter over the agent's private draws, own move forced (decision 0025)"
                }
                LikelihoodMethod::MeanField => {
                    "mean-field agent: private draws replaced by their distributions, goal and reset branches (decision 0029)"
                }
            },
            "likelihood_method": c.settings.method.name(),
            "particles": c.settings.particles,
            "islands": c.settings.islands,
            "seed": c.settings.seed,
            "grid_points": c.grid_points,
            "evaluations": fit.evaluations,
            "resamplings_at_estimate": fit.best.resamplings,
        },
        "config": c.recorded,
        "bag_seed": c.recorded.seed,
        "crate_version": env!("CARGO_PKG_VERSION"),
    })
}

/// The header of `moves.csv`.
pub const MOVES_HEADER: &str = "run,trial,step,cell,move,p_move,surprise,belief_blue_blue,belief_red_red,p_long";

/// `moves.csv`: per move its probability, surprise `−ln p`, the agent's belief in the two
/// shared goals and its probability of a long plan.
pub fn moves_csv(moves: &[MoveScore]) -> String {
    let mut out = String::from(MOVES_HEADER);
    out.push('\n');
    for m in moves {
        out.push_str(&format!(
            "{},{},{},{},{},{:.6e},{:.6},{:.6},{:.6},{:.6}\n",
            m.key.trial.run,
            m.key.trial.trial,
            m.key.step,
            m.cell.number(),
            m.r#move.name(),
            m.p_move,
            -m.p_move.ln(),
            m.belief[Context::BB.index()],
            m.belief[Context::RR.index()],
            m.p_long
        ));
    }
    out
}
