//! Model comparison for one recorded seat (issue 12 item 2): the reference model, the
//! no-epistemic control (`efe: risk_only`), the model without interactive inference
//! (`a3: uniform`), the reference as the mean-field agent (decision 0029), each fitted with
//! the same parameters, and the model-free distance baseline, compared by AIC and BIC.

use super::baseline::fit_baseline;
use super::estimate::{fit, FitSpec};
use super::filter::LikelihoodMethod;
use super::record::SeatRecord;
use crate::dyad::Experiment;
use crate::engine::{EfeTerms, LikelihoodConditioning};
use crate::error::SimError;
use crate::maze::CueKind;

/// The models compared, in order.
pub const MODELS: [&str; 5] = ["reference", "risk_only", "no_interactive_inference", "mean_field", "distance_baseline"];

/// One model's fit of one seat.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelScore {
    /// The model's name (one of [`MODELS`]).
    pub model: &'static str,
    /// Fitted parameters.
    pub k: usize,
    /// Moves scored.
    pub n_moves: usize,
    /// The maximised log-likelihood.
    pub log_likelihood: f64,
    /// Its Monte-Carlo standard error (0 for the baseline, which is exact).
    pub std_error: f64,
    /// `2k − 2 ln L`.
    pub aic: f64,
    /// `k ln n − 2 ln L`.
    pub bic: f64,
    /// The estimates, `name=value`.
    pub estimates: Vec<(String, f64)>,
}

fn score(model: &'static str, k: usize, n: usize, ll: f64, se: f64, estimates: Vec<(String, f64)>) -> ModelScore {
    let kf = k as f64;
    ModelScore {
        model,
        k,
        n_moves: n,
        log_likelihood: ll,
        std_error: se,
        aic: 2.0 * kf - 2.0 * ll,
        bic: kf * (n as f64).ln() - 2.0 * ll,
        estimates,
    }
}

/// Fits every model of [`MODELS`] to `record`: `reference` has the full expected free energy
/// and the salience cue, `risk_only` drops the ambiguity term, `no_interactive_inference`
/// makes the cue uniform, each with `spec`'s likelihood; `mean_field` is `reference` as the
/// mean-field agent (decision 0029; left out where the variant's conditioning is one it does
/// not support, and the same as `reference` when `spec` already fits the mean-field agent).
/// Every other variant switch is `exp`'s.
pub fn compare(exp: &Experiment, record: &SeatRecord, spec: &FitSpec) -> Result<Vec<ModelScore>, SimError> {
    let mut scores = Vec::with_capacity(MODELS.len());
    let mean_field_fits = exp.variant.likelihood_conditioning == LikelihoodConditioning::TrueProcessStates;
    for model in &MODELS[..4] {
        let mut variant_exp = exp.clone();
        let mut model_spec = spec.clone();
        // The two switches that tell the models apart; the bag's other switches stay.
        let (efe, a3) = match *model {
            "risk_only" => (EfeTerms::RiskOnly, CueKind::Salience),
            "no_interactive_inference" => (EfeTerms::Full, CueKind::Uniform),
            _ => (EfeTerms::Full, CueKind::Salience),
        };
        if *model == "mean_field" {
            if !mean_field_fits {
                continue;
            }
            model_spec.settings.method = LikelihoodMethod::MeanField;
        }
        (variant_exp.variant.efe, variant_exp.variant.a3) = (efe, a3);
        let f = fit(&variant_exp, record, &model_spec)?;
        let estimates = f.estimates.iter().map(|e| (e.param.name().to_string(), e.estimate)).collect();
        scores.push(score(model, spec.params.len(), f.n_moves, f.best.log_likelihood, f.best.std_error, estimates));
    }
    let b = fit_baseline(record, &exp.maze, spec.settings.lapse);
    scores.push(score(MODELS[4], 1, b.n_moves, b.log_likelihood, 0.0, vec![("kappa".into(), b.kappa)]));
    Ok(scores)
}

/// The model with the lowest criterion (`by`: AIC or BIC of a score).
pub fn winner(scores: &[ModelScore], by: impl Fn(&ModelScore) -> f64) -> Option<&'static str> {
    scores.iter().min_by(|a, b| by(a).total_cmp(&by(b))).map(|s| s.model)
}
