//! `manifest.json`: what produced a directory of outputs.

use crate::config::ExperimentConfig;
use serde::Serialize;

/// The git revision the binary was built from, if the build could tell.
pub const GIT_REVISION: Option<&str> = option_env!("INTERACTIVE_INFERENCE_GIT_REVISION");

/// Description of the random streams, written into every manifest.
pub const RNG_DESCRIPTION: &str = "ChaCha20 (rand_chacha 0.9); key = SeedableRng::seed_from_u64(seed); \
three streams per run (1-based): 3*run+0 world (each agent's next own position and own-position \
observation, seat order), 3*run+1 white and 3*run+2 grey (every other draw of that agent); uniform f64 \
in [0,1) via rand::Rng::random; categorical draws take the first index with r < cumsum(p)";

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

/// The manifest text for a batch.
pub fn manifest_json(
    cfg: &ExperimentConfig,
    command: &[String],
    seed: u64,
    runs: usize,
    files: &[&str],
) -> Result<String, serde_json::Error> {
    let m = Manifest {
        crate_name: env!("CARGO_PKG_NAME"),
        crate_version: env!("CARGO_PKG_VERSION"),
        git_revision: GIT_REVISION,
        command,
        config_file: cfg.file.display().to_string(),
        config_node: &cfg.node,
        config: &cfg.raw,
        experiment: &cfg.experiment,
        seed,
        runs,
        trials: cfg.experiment.trials,
        rng: RNG_DESCRIPTION,
        files,
    };
    let mut s = serde_json::to_string_pretty(&m)?;
    s.push('\n');
    Ok(s)
}
