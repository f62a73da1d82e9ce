//! What produced an output, written the same way into every output that needs it:
//! `manifest.json` of a run directory, a bag's `metadata.yaml` (`custom_data`) and the world's
//! latched `world/parameters`. One type, [`Provenance`], so they cannot drift apart.

use crate::config::ExperimentConfig;
use serde::Serialize;
use std::collections::BTreeMap;

/// The git revision the binary was built from, if the build could tell.
pub const GIT_REVISION: Option<&str> = option_env!("INTERACTIVE_INFERENCE_GIT_REVISION");

/// Description of the random streams, written into every manifest.
pub const RNG_DESCRIPTION: &str = "ChaCha20 (rand_chacha 0.9); key = SeedableRng::seed_from_u64(seed); \
three streams per run (1-based): 3*run+0 world (each agent's next own position and own-position \
observation, seat order), 3*run+1 white and 3*run+2 grey (every other draw of that agent); uniform f64 \
in [0,1) via rand::Rng::random; categorical draws take the first index with r < cumsum(p)";

/// The config (as parsed, overrides applied), where it came from, the seed and runs, the
/// crate and the RNG of an output.
#[derive(Debug, Clone, Copy)]
pub struct Provenance<'a> {
    cfg: &'a ExperimentConfig,
}

#[derive(Serialize)]
struct Manifest<'a> {
    crate_name: &'static str,
    crate_version: &'static str,
    git_revision: Option<&'static str>,
    command: &'a [String],
    config_file: String,
    config_node: &'a str,
    config: &'a crate::config::RawParams,
    experiment: &'a crate::dyad::Experiment,
    seed: u64,
    runs: usize,
    trials: usize,
    rng: &'static str,
    files: &'a [&'a str],
}

impl<'a> Provenance<'a> {
    /// The provenance of outputs of `cfg`.
    pub fn of(cfg: &'a ExperimentConfig) -> Self {
        Self { cfg }
    }

    /// `manifest.json` of a run directory: also the command line and the files written.
    pub fn manifest_json(&self, command: &[String], files: &[&str]) -> Result<String, serde_json::Error> {
        let (cfg, exp) = (self.cfg, &self.cfg.experiment);
        let m = Manifest {
            crate_name: env!("CARGO_PKG_NAME"),
            crate_version: env!("CARGO_PKG_VERSION"),
            git_revision: GIT_REVISION,
            command,
            config_file: cfg.file.display().to_string(),
            config_node: &cfg.node,
            config: &cfg.raw,
            experiment: exp,
            seed: exp.seed,
            runs: exp.runs,
            trials: exp.trials,
            rng: RNG_DESCRIPTION,
            files,
        };
        let mut s = serde_json::to_string_pretty(&m)?;
        s.push('\n');
        Ok(s)
    }

    /// A bag's `custom_data`; `source` says how the bag was made when not offline.
    pub fn bag_custom_data(&self, source: Option<&str>) -> Result<BTreeMap<String, String>, serde_yaml::Error> {
        let exp = &self.cfg.experiment;
        let mut custom = BTreeMap::new();
        custom.insert("experiment".to_string(), exp.name.clone());
        custom.insert("seed".to_string(), exp.seed.to_string());
        custom.insert("runs".to_string(), exp.runs.to_string());
        custom.insert("crate_version".to_string(), env!("CARGO_PKG_VERSION").to_string());
        custom.insert("config".to_string(), serde_yaml::to_string(&self.cfg.raw)?);
        custom.insert("rng".to_string(), RNG_DESCRIPTION.to_string());
        if let Some(source) = source {
            custom.insert("source".to_string(), source.to_string());
        }
        Ok(custom)
    }

    /// The JSON of the world's latched `world/parameters`.
    pub fn parameters_json(&self) -> String {
        let exp = &self.cfg.experiment;
        serde_json::json!({
            "config_file": self.cfg.file.display().to_string(),
            "config": self.cfg.raw,
            "experiment": exp,
            "seed": exp.seed,
            "runs": exp.runs,
            "crate_version": env!("CARGO_PKG_VERSION"),
            "rng": RNG_DESCRIPTION,
        })
        .to_string()
    }
}
