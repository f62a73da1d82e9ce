//! The study file (`study --config STUDY.yaml`): the agents' experiment, the person's seat,
//! the conditions (parameter overrides of the experiment), blocks, practice, time limits. Read
//! once, checked once; every error names the file, the field and the value.

use crate::error::ConfigError;
use crate::maze::Seat;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The file's YAML shape.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawStudy {
    study: String,
    #[serde(default)]
    description: String,
    experiment: PathBuf,
    person: String,
    seed: u64,
    practice_trials: u32,
    trials_per_block: u32,
    #[serde(default = "one")]
    blocks_per_condition: u32,
    step_timeout: f64,
    pause_between_trials: f64,
    #[serde(default = "default_port")]
    http_port: u16,
    #[serde(default = "default_live_view_port")]
    live_view_port: u16,
    #[serde(default = "yes")]
    live_view: bool,
    conditions: Vec<RawCondition>,
}

fn one() -> u32 {
    1
}

fn default_port() -> u16 {
    8080
}

fn default_live_view_port() -> u16 {
    8765
}

fn yes() -> bool {
    true
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCondition {
    name: String,
    #[serde(default)]
    set: serde_yaml::Mapping,
}

/// A condition: a name and the experiment parameters it sets (dotted names, YAML values).
#[derive(Debug, Clone, PartialEq)]
pub struct Condition {
    /// Its name, in folder names and the outputs.
    pub name: String,
    /// `(dotted name, YAML value)` pairs, in the file's order.
    pub set: Vec<(String, String)>,
}

/// A checked study.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyConfig {
    /// The study file.
    pub file: PathBuf,
    /// The study's name.
    pub name: String,
    /// What it is for.
    pub description: String,
    /// The agents' experiment (a parameter file), resolved against the study file's folder.
    pub experiment: PathBuf,
    /// The person's seat; the model agent takes every other.
    pub person: Seat,
    /// The study's seed; each block's is derived from it (`study::plan`).
    pub seed: u64,
    /// Practice trials before the first block.
    pub practice_trials: u32,
    /// Recorded trials in each block.
    pub trials_per_block: u32,
    /// Blocks of each condition.
    pub blocks_per_condition: u32,
    /// The step time limit, seconds.
    pub step_timeout: f64,
    /// How long a trial's result is shown before the next trial, seconds.
    pub pause_between_trials: f64,
    /// The participant page's port on loopback (0: any free port).
    pub http_port: u16,
    /// The experimenter's live view (Foxglove WebSocket) port on loopback, if it runs.
    pub live_view_port: Option<u16>,
    /// The conditions, in the file's order (the Latin square permutes them).
    pub conditions: Vec<Condition>,
}

/// Largest study file read.
const MAX_STUDY_BYTES: u64 = 1 << 20;

impl StudyConfig {
    /// Reads and checks `file`.
    pub fn load(file: &Path) -> Result<Self, ConfigError> {
        let origin = crate::config::ParamSource::File(file.to_path_buf());
        let parse = |message: String| ConfigError::Parse { origin: origin.clone(), message };
        let size = std::fs::metadata(file).map_err(|e| parse(e.to_string()))?.len();
        if size > MAX_STUDY_BYTES {
            return Err(parse(format!("{size} bytes: a study file may hold at most {MAX_STUDY_BYTES}")));
        }
        let text = std::fs::read_to_string(file).map_err(|e| parse(e.to_string()))?;
        Self::parse(file, &text)
    }

    /// Parses study-file text (`file` names it in errors and anchors the experiment's path).
    pub fn parse(file: &Path, text: &str) -> Result<Self, ConfigError> {
        let origin = crate::config::ParamSource::File(file.to_path_buf());
        let raw: RawStudy = serde_path_to_error::deserialize(serde_yaml::Deserializer::from_str(text))
            .map_err(|e| ConfigError::Parse { origin: origin.clone(), message: e.to_string() })?;
        let invalid = |key: &str, value: String, reason: &str| ConfigError::Invalid {
            origin: origin.clone(),
            key: key.to_string(),
            value,
            reason: reason.to_string(),
        };
        let person = Seat::from_name(&raw.person)
            .ok_or_else(|| invalid("person", raw.person.clone(), "expected white or grey"))?;
        if raw.study.is_empty() || !raw.study.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-') {
            return Err(invalid("study", raw.study.clone(), "expected a name of letters, digits, _ and -"));
        }
        if !(1..=1000).contains(&raw.trials_per_block) {
            return Err(invalid("trials_per_block", raw.trials_per_block.to_string(), "expected 1..1000"));
        }
        if !(1..=100).contains(&raw.blocks_per_condition) {
            return Err(invalid("blocks_per_condition", raw.blocks_per_condition.to_string(), "expected 1..100"));
        }
        if raw.practice_trials > 100 {
            return Err(invalid("practice_trials", raw.practice_trials.to_string(), "expected 0..100"));
        }
        let seconds = |key: &str, s: f64, least: f64| {
            if s.is_finite() && s >= least && s <= crate::config::MAX_SECONDS {
                Ok(s)
            } else {
                Err(invalid(key, s.to_string(), &format!("expected seconds from {least} to 1e6")))
            }
        };
        let step_timeout = seconds("step_timeout", raw.step_timeout, 0.1)?;
        let pause_between_trials = seconds("pause_between_trials", raw.pause_between_trials, 0.0)?;
        let conditions = conditions(&raw.conditions, &invalid)?;
        let base = file.parent().unwrap_or(Path::new("."));
        Ok(Self {
            file: file.to_path_buf(),
            name: raw.study,
            description: raw.description,
            experiment: base.join(&raw.experiment),
            person,
            seed: raw.seed,
            practice_trials: raw.practice_trials,
            trials_per_block: raw.trials_per_block,
            blocks_per_condition: raw.blocks_per_condition,
            step_timeout,
            pause_between_trials,
            http_port: raw.http_port,
            live_view_port: raw.live_view.then_some(raw.live_view_port),
            conditions,
        })
    }

    /// The blocks in a session: conditions × blocks per condition.
    pub fn blocks(&self) -> usize {
        self.conditions.len() * self.blocks_per_condition as usize
    }
}

fn conditions(
    raw: &[RawCondition],
    invalid: &dyn Fn(&str, String, &str) -> ConfigError,
) -> Result<Vec<Condition>, ConfigError> {
    if raw.is_empty() || raw.len() > 26 {
        return Err(invalid("conditions", raw.len().to_string(), "expected 1 to 26 conditions"));
    }
    let mut out: Vec<Condition> = Vec::with_capacity(raw.len());
    for (i, c) in raw.iter().enumerate() {
        let field = format!("conditions[{i}].name");
        if c.name.is_empty() || !c.name.chars().all(|ch| ch.is_ascii_alphanumeric() || ch == '_' || ch == '-') {
            return Err(invalid(&field, c.name.clone(), "expected a name of letters, digits, _ and -"));
        }
        if out.iter().any(|o| o.name == c.name) {
            return Err(invalid(&field, c.name.clone(), "two conditions have this name"));
        }
        let mut set = Vec::with_capacity(c.set.len());
        for (k, v) in &c.set {
            let key = k.as_str().filter(|k| !k.is_empty()).ok_or_else(|| {
                invalid(&format!("conditions[{i}].set"), format!("{k:?}"), "keys are dotted parameter names")
            })?;
            if crate::config::is_node_parameter(key) {
                return Err(invalid(
                    &format!("conditions[{i}].set.{key}"),
                    String::new(),
                    "a node's parameter: the study sets those itself",
                ));
            }
            let value = serde_yaml::to_string(v).map(|s| s.trim().to_string()).unwrap_or_default();
            set.push((key.to_string(), value));
        }
        out.push(Condition { name: c.name.clone(), set });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    const STUDY: &str = "study: pilot\nexperiment: sim2_leader_red.yaml\nperson: white\nseed: 7\npractice_trials: 1\n\
        trials_per_block: 3\nstep_timeout: 10\npause_between_trials: 1.5\nconditions:\n\
        - {name: agent_leads_red, set: {joint_goal: red, grey.role: leader, white.role: follower}}\n\
        - {name: agent_follows, set: {white.role: leader, grey.role: follower}}\n";

    #[test]
    fn a_study_file_is_read_with_its_conditions() {
        let s = StudyConfig::parse(Path::new("config/study.yaml"), STUDY).unwrap();
        assert_eq!(s.experiment, Path::new("config/sim2_leader_red.yaml"));
        assert_eq!(s.conditions[0].set[1], ("grey.role".to_string(), "leader".to_string()));
        assert_eq!((s.blocks(), s.http_port, s.person), (2, 8080, Seat::White));
        assert_eq!(s.live_view_port, Some(8765));
        let off = StudyConfig::parse(Path::new("s.yaml"), &format!("{STUDY}live_view: false\n")).unwrap();
        assert_eq!(off.live_view_port, None);
    }

    #[test]
    fn the_shipped_example_study_parses_with_every_condition() {
        let s = StudyConfig::load(Path::new("config/studies/example.yaml")).unwrap();
        assert_eq!(s.conditions.len(), 4);
        for c in &s.conditions {
            let mut tree = crate::config::ParamTree::load(&s.experiment).unwrap();
            for (k, v) in &c.set {
                tree.set(k, v, format!("-p {k}:={v}")).unwrap();
            }
            let exp = tree.experiment().unwrap_or_else(|e| panic!("{}: {e}", c.name)).experiment;
            assert!(exp.seats().contains(&s.person));
        }
    }

    #[test]
    fn bad_values_name_the_field() {
        let bad = STUDY.replace("person: white", "person: blue");
        let e = StudyConfig::parse(Path::new("s.yaml"), &bad).unwrap_err().to_string();
        assert!(e.contains("person") && e.contains("blue"), "{e}");
        let bad = STUDY.replace("grey.role: follower", "out: /tmp");
        let e = StudyConfig::parse(Path::new("s.yaml"), &bad).unwrap_err().to_string();
        assert!(e.contains("conditions[1].set.out"), "{e}");
        let bad = STUDY.replace("trials_per_block: 3", "trials_per_block: 0");
        assert!(StudyConfig::parse(Path::new("s.yaml"), &bad).unwrap_err().to_string().contains("trials_per_block"));
        let bad = STUDY.replace("seed: 7", "seed: 7\nseeds: 8");
        assert!(StudyConfig::parse(Path::new("s.yaml"), &bad).unwrap_err().to_string().contains("seeds"));
    }
}
