//! The golden-trace format of `shared/fixtures/README.md` (traces of the authors' code).
//! All indices in the file are 1-based.

use serde::Deserialize;

/// A whole trace file.
#[derive(Debug, Clone, Deserialize)]
pub struct Trace {
    /// Experiment key, e.g. `FF`.
    pub experiment: String,
    /// The code's test name.
    #[serde(default)]
    pub test_name: String,
    /// Repetition index.
    pub repetition: u32,
    /// Number of trials recorded.
    pub n_trials: usize,
    /// Horizon.
    #[serde(rename = "T")]
    pub horizon: usize,
    /// `FE` or `KL`.
    pub modality: String,
    /// 1 for the uniform-cue control.
    #[serde(rename = "NoClue")]
    pub no_clue: u8,
    /// Agent 1's policy table, `[t][k]`.
    #[serde(rename = "V1")]
    pub v1: Vec<Vec<usize>>,
    /// Agent 2's policy table.
    #[serde(rename = "V2")]
    pub v2: Vec<Vec<usize>>,
    /// Trials.
    pub trials: Vec<TraceTrial>,
}

/// One trial.
#[derive(Debug, Clone, Deserialize)]
pub struct TraceTrial {
    /// 1-based trial.
    pub trial: usize,
    /// Models rebuilt before it.
    pub rebuild: bool,
    /// Steps executed.
    pub t_end: usize,
    /// `red`, `blue` or `fail`.
    pub outcome: String,
    /// Failure-reset uniforms.
    pub reset_draws: Option<[f64; 2]>,
    /// Both agents.
    pub agents: Vec<TraceAgent>,
}

/// One agent in one trial.
#[derive(Debug, Clone, Deserialize)]
pub struct TraceAgent {
    /// 1 white, 2 grey.
    pub agent: usize,
    /// 1 leader, 0 follower.
    pub role: u8,
    /// 1 blue, 0 red.
    pub square: u8,
    /// Belief at the last build.
    #[serde(rename = "build_CB")]
    pub build_cb: Vec<f64>,
    /// 1-based private context.
    pub true_context: usize,
    /// Raw prior.
    pub d2: Vec<f64>,
    /// Normalised priors.
    #[serde(rename = "D")]
    pub d: Vec<Vec<f64>>,
    /// Log priors.
    #[serde(rename = "lnD")]
    pub ln_d: Vec<Vec<f64>>,
    /// Log preferences.
    #[serde(rename = "lnC")]
    pub ln_c: Vec<Vec<f64>>,
    /// α.
    pub alpha: f64,
    /// β.
    pub beta: f64,
    /// λ.
    pub lambda: f64,
    /// Precision iterations.
    #[serde(rename = "N_iter")]
    pub n_iter: usize,
    /// Salience tables on rebuild trials.
    pub salience: Option<TraceSalience>,
    /// Steps.
    pub steps: Vec<TraceStep>,
    /// Own final position.
    pub final_position: usize,
    /// Belief for the next trial.
    pub d2_next: Vec<f64>,
}

/// Salience tables of one build.
#[derive(Debug, Clone, Deserialize)]
pub struct TraceSalience {
    /// Attenuating mass.
    pub m: f64,
    /// Goal used.
    pub square: u8,
    /// ξ, `[goal][s]` (row 0 blue).
    pub xi: Vec<Vec<f64>>,
    /// ξ̃.
    pub xi_att: Vec<Vec<f64>>,
    /// ξ̂.
    pub xi_sharp: Vec<Vec<f64>>,
    /// `val[s][s']`.
    pub val: Vec<Vec<f64>>,
    /// `kappa[c][s][s']`.
    pub kappa: Vec<Vec<Vec<f64>>>,
}

/// One step of one agent.
#[derive(Debug, Clone, Deserialize)]
pub struct TraceStep {
    /// 1-based step.
    pub t: usize,
    /// Process states after the exchange.
    pub s: [usize; 3],
    /// Observations after the exchange.
    pub o: [usize; 4],
    /// Own sampled previous joint action.
    pub u_prev_sampled: Option<usize>,
    /// Corrected previous joint action.
    pub u_prev_corrected: Option<usize>,
    /// s3 before the exchange.
    pub s3_before_exchange: Option<usize>,
    /// o2 before the exchange.
    pub o2_before_exchange: Option<usize>,
    /// Exchange resampling distribution.
    pub s3_resample_p: Option<Vec<f64>>,
    /// Posterior marginals.
    #[serde(rename = "X")]
    pub x: Vec<Vec<f64>>,
    /// Allowed policies (original numbers).
    pub allowed: Vec<u16>,
    /// Values of the allowed policies.
    #[serde(rename = "G")]
    pub g: Vec<f64>,
    /// Policy posterior.
    pub pi: Vec<f64>,
    /// Precision.
    #[serde(rename = "W")]
    pub w: f64,
    /// Precision per iteration.
    #[serde(rename = "W_iter")]
    pub w_iter: Vec<f64>,
    /// Action marginal.
    #[serde(rename = "P")]
    pub p: Vec<f64>,
    /// Sampled joint action.
    pub u: usize,
    /// Next process states.
    pub s_next: Option<[usize; 3]>,
    /// Next observations.
    pub o_next: Option<[usize; 4]>,
}

/// Largest trace file read (the golden traces are about 300 KB).
pub const MAX_TRACE_BYTES: u64 = 64 << 20;

/// Most trials and precision iterations a trace may ask for.
pub const MAX_TRACE_TRIALS: usize = 10_000;

/// Reads, parses and checks a trace file.
pub fn load(path: &std::path::Path) -> Result<Trace, String> {
    let text = crate::config::read_limited(path, MAX_TRACE_BYTES).map_err(|e| e.to_string())?;
    let trace: Trace = serde_json::from_str(&text).map_err(|e| format!("{}: not a trace file: {e}", path.display()))?;
    trace.check().map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(trace)
}

impl Trace {
    /// Checks every shape and range the replay relies on; the error names the trial, agent and
    /// field.
    pub fn check(&self) -> Result<(), String> {
        if self.horizon != 9 {
            return Err(format!("`T` = {}: the paper's plans have horizon 9", self.horizon));
        }
        if self.n_trials > MAX_TRACE_TRIALS || self.n_trials > self.trials.len() {
            return Err(format!("`n_trials` = {}: {} trials are recorded", self.n_trials, self.trials.len()));
        }
        for t in &self.trials {
            if t.agents.len() != 2 {
                return Err(format!("trial {}: {} agents, expected 2", t.trial, t.agents.len()));
            }
            for (i, a) in t.agents.iter().enumerate() {
                a.check(self.horizon).map_err(|e| format!("trial {}, agent {}: {e}", t.trial, i + 1))?;
            }
        }
        Ok(())
    }
}

fn rows(field: &str, v: &[Vec<f64>], n: usize) -> Result<(), String> {
    if v.len() == n {
        Ok(())
    } else {
        Err(format!("`{field}` has {} rows, expected {n}", v.len()))
    }
}

fn len(field: &str, n_found: usize, n: usize) -> Result<(), String> {
    if n_found == n {
        Ok(())
    } else {
        Err(format!("`{field}` has {n_found} entries, expected {n}"))
    }
}

impl TraceAgent {
    fn check(&self, horizon: usize) -> Result<(), String> {
        rows("D", &self.d, 3)?;
        rows("lnD", &self.ln_d, 3)?;
        rows("lnC", &self.ln_c, 4)?;
        for (field, v) in [("build_CB", &self.build_cb), ("d2", &self.d2), ("d2_next", &self.d2_next)] {
            len(field, v.len(), 4)?;
        }
        let (lo, hi) = crate::config::limits::PRECISION_RANGE;
        for (field, v) in [("alpha", self.alpha), ("beta", self.beta)] {
            if !(lo..=hi).contains(&v) {
                return Err(format!("`{field}` = {v}: expected a number in [{lo:e}, {hi:e}]"));
            }
        }
        if !(0.0..=1.0).contains(&self.lambda) {
            return Err(format!("`lambda` = {}: expected a number in [0, 1]", self.lambda));
        }
        if !(1..=1000).contains(&self.n_iter) {
            return Err(format!("`N_iter` = {}: expected 1..=1000", self.n_iter));
        }
        if !(1..=4).contains(&self.true_context) {
            return Err(format!("`true_context` = {}: expected 1..=4", self.true_context));
        }
        if let Some(s) = &self.salience {
            rows("salience.xi", &s.xi, 2)?;
            rows("salience.xi_att", &s.xi_att, 2)?;
            rows("salience.xi_sharp", &s.xi_sharp, 2)?;
        }
        if self.steps.len() > horizon {
            return Err(format!("{} steps, more than the horizon {horizon}", self.steps.len()));
        }
        for s in &self.steps {
            rows(&format!("steps[t={}].X", s.t), &s.x, 3)?;
        }
        Ok(())
    }
}
