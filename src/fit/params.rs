//! The parameters a fit can estimate, their scales and search ranges (decision 0025). The
//! agent parameters are those of the fitted seat's precision prior (MODEL.md §7.2(c)); `eta`
//! is the between-trial reinforcement rate (§10); `lapse` the probability of a move the
//! model did not choose.

use super::filter::FilterSettings;
use crate::dyad::Experiment;
use crate::maze::Seat;

/// A fitted parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FitParam {
    /// Shape α of the precision prior.
    Alpha,
    /// Rate β of the precision prior.
    Beta,
    /// Update rate λ of the precision iterations.
    Lambda,
    /// Between-trial reinforcement rate η.
    Eta,
    /// Lapse rate ε.
    Lapse,
}

/// How a parameter is searched: positive ones on a log scale, rates in (0, 1) on a logit one.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    /// `ln x`.
    Log,
    /// `ln(x / (1 − x))`.
    Logit,
}

impl Scale {
    /// The search coordinate of `x`.
    pub fn to_search(self, x: f64) -> f64 {
        match self {
            Scale::Log => x.ln(),
            Scale::Logit => (x / (1.0 - x)).ln(),
        }
    }

    /// The value at search coordinate `z`.
    pub fn from_search(self, z: f64) -> f64 {
        match self {
            Scale::Log => z.exp(),
            Scale::Logit => 1.0 / (1.0 + (-z).exp()),
        }
    }
}

impl FitParam {
    /// Every parameter, in the order fits report them.
    pub const ALL: [FitParam; 5] = [FitParam::Alpha, FitParam::Beta, FitParam::Lambda, FitParam::Eta, FitParam::Lapse];

    /// Its name on the command line and in `fit.json`.
    pub const fn name(self) -> &'static str {
        match self {
            FitParam::Alpha => "alpha",
            FitParam::Beta => "beta",
            FitParam::Lambda => "lambda",
            FitParam::Eta => "eta",
            FitParam::Lapse => "lapse",
        }
    }

    /// The parameter called `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.name() == name)
    }

    /// Its search scale.
    pub const fn scale(self) -> Scale {
        match self {
            FitParam::Alpha | FitParam::Beta | FitParam::Eta => Scale::Log,
            FitParam::Lambda | FitParam::Lapse => Scale::Logit,
        }
    }

    /// The range searched (the prior of the fit is flat on the search scale within it).
    pub const fn range(self) -> (f64, f64) {
        match self {
            FitParam::Alpha => (2.0, 1024.0),
            FitParam::Beta => (0.25, 64.0),
            FitParam::Lambda => (0.02, 0.98),
            FitParam::Eta => (0.02, 20.0),
            FitParam::Lapse => (0.001, 0.5),
        }
    }

    /// Its value in `exp` (for `seat`) and `settings`.
    pub fn value(self, exp: &Experiment, seat: Seat, settings: &FilterSettings) -> f64 {
        let precision = exp.agent(seat).precision;
        match self {
            FitParam::Alpha => precision.alpha,
            FitParam::Beta => precision.beta,
            FitParam::Lambda => precision.lambda,
            FitParam::Eta => exp.between_trials.eta,
            FitParam::Lapse => settings.lapse,
        }
    }

    /// Sets it to `x`. None of them reaches a model's tables or a step's policy values (the
    /// precision prior, the between-trial update and the lapse act after them), which is what
    /// lets the likelihoods of one fit share those values (decision 0026): a parameter that did
    /// would need its value in the values' key.
    pub fn set(self, exp: &mut Experiment, seat: Seat, settings: &mut FilterSettings, x: f64) {
        let precision = &mut exp.agents[seat.index()].precision;
        match self {
            FitParam::Alpha => precision.alpha = x,
            FitParam::Beta => precision.beta = x,
            FitParam::Lambda => precision.lambda = x,
            FitParam::Eta => exp.between_trials.eta = x,
            FitParam::Lapse => settings.lapse = x,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scales_round_trip_and_names_parse() {
        for p in FitParam::ALL {
            assert_eq!(FitParam::from_name(p.name()), Some(p));
            let (lo, hi) = p.range();
            for x in [lo, (lo + hi) / 2.0, hi] {
                let back = p.scale().from_search(p.scale().to_search(x));
                assert!((back - x).abs() < 1e-12 * x.max(1.0), "{}: {x} -> {back}", p.name());
            }
        }
        assert_eq!(FitParam::from_name("gamma"), None);
    }
}
