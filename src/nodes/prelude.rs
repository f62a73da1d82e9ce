//! The prelude file (decision 0020): what a stopped session played, as `study --resume` hands
//! it to the nodes that come back (`-p resume_from:=prelude.json`). Checked once here into a
//! [`Prelude`]; the machines replay it (`protocol::fast_forward`).

use crate::config::Partner;
use crate::error::NodeError;
use crate::maze::{Move, Seat};
use crate::protocol::{EndedTrial, Prelude, TrialKey};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Largest prelude file read (a session of thousands of trials is far below).
const MAX_PRELUDE_BYTES: u64 = 16 << 20;

/// The file's JSON shape.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Eq)]
#[serde(deny_unknown_fields)]
pub struct PreludeFile {
    /// The person's seat.
    pub person: String,
    /// How the model agents played: `external` (receding horizon, decision 0012) or `model`.
    pub agent_partner: String,
    /// The trials that ended, in order.
    pub trials: Vec<PreludeTrial>,
}

/// One ended trial in the file.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Eq)]
#[serde(deny_unknown_fields)]
pub struct PreludeTrial {
    /// Run (1-based).
    pub run: u32,
    /// Trial (1-based).
    pub trial: u32,
    /// The person's moves by step (`up`, `down`, `left`, `right`, `stay`).
    pub moves: Vec<String>,
    /// `red`, `blue` or `fail`.
    pub outcome: String,
    /// Steps executed.
    pub steps: usize,
    /// The world's reason, as in `outcomes.csv` (`timeout: white`), or empty.
    pub reason: String,
}

/// A checked prelude and how the agents played.
#[derive(Debug, Clone)]
pub struct LoadedPrelude {
    /// The trials to replay.
    pub prelude: Prelude,
    /// The agents' partner setting when they were recorded.
    pub agent_partner: Partner,
}

/// The experiment as agents with `partner` play it: a partner outside the model makes them
/// re-plan at every step (decision 0012). The world replays a prelude with it too, since it
/// replays the agents' moves.
pub fn agents_experiment(exp: &crate::dyad::Experiment, partner: Partner) -> crate::dyad::Experiment {
    let mut exp = exp.clone();
    if let Some(filter) = partner.policy_filter() {
        exp.variant.policy_filter = filter;
    }
    exp
}

/// How many trials a resumed node replays (`-p resume_from`), none without a prelude: the
/// recorder and the live view wait only for the outcomes after them.
pub fn replayed_trials(path: Option<&Path>) -> Result<usize, NodeError> {
    Ok(path.map(load).transpose()?.map_or(0, |p| p.prelude.trials.len()))
}

/// Reads and checks `path`; an error names the file, the field and the value.
pub fn load(path: &Path) -> Result<LoadedPrelude, NodeError> {
    let bad = |what: String| NodeError::Setup(format!("-p resume_from:={}: {what}", path.display()));
    let size = std::fs::metadata(path).map_err(|e| bad(e.to_string()))?.len();
    if size > MAX_PRELUDE_BYTES {
        return Err(bad(format!("{size} bytes, more than the {MAX_PRELUDE_BYTES} a prelude may hold")));
    }
    let text = std::fs::read_to_string(path).map_err(|e| bad(e.to_string()))?;
    let file: PreludeFile = serde_json::from_str(&text).map_err(|e| bad(e.to_string()))?;
    check(&file).map_err(bad)
}

fn check(file: &PreludeFile) -> Result<LoadedPrelude, String> {
    let person =
        Seat::from_name(&file.person).ok_or_else(|| format!("person = {:?}: expected white or grey", file.person))?;
    let agent_partner = match file.agent_partner.as_str() {
        "external" => Partner::External,
        "model" => Partner::Model,
        other => return Err(format!("agent_partner = {other:?}: expected external or model")),
    };
    let trials = file.trials.iter().enumerate().map(|(i, t)| trial(i, t)).collect::<Result<_, _>>()?;
    Ok(LoadedPrelude { prelude: Prelude { person, trials }, agent_partner })
}

fn trial(i: usize, t: &PreludeTrial) -> Result<EndedTrial, String> {
    let moves = t
        .moves
        .iter()
        .enumerate()
        .map(|(s, m)| Move::from_name(m).ok_or_else(|| format!("trials[{i}].moves[{s}] = {m:?}: not a move")))
        .collect::<Result<_, _>>()?;
    if crate::dyad::TrialResult::from_name(&t.outcome).is_none() {
        return Err(format!("trials[{i}].outcome = {:?}: expected red, blue or fail", t.outcome));
    }
    let timed_out = match t.reason.strip_prefix("timeout: ") {
        Some(seats) => seats
            .split(", ")
            .map(|s| {
                Seat::from_name(s).ok_or_else(|| format!("trials[{i}].reason = {:?}: {s:?} is not a seat", t.reason))
            })
            .collect::<Result<_, _>>()?,
        None if t.reason.is_empty() => Vec::new(),
        None => return Err(format!("trials[{i}].reason = {:?}: only timeouts can be replayed", t.reason)),
    };
    if t.run == 0 || t.trial == 0 {
        return Err(format!("trials[{i}]: run {} trial {}: both count from 1", t.run, t.trial));
    }
    Ok(EndedTrial { key: TrialKey::new(t.run, t.trial), moves, result: t.outcome.clone(), steps: t.steps, timed_out })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file() -> PreludeFile {
        PreludeFile {
            person: "white".into(),
            agent_partner: "external".into(),
            trials: vec![PreludeTrial {
                run: 1,
                trial: 1,
                moves: vec!["up".into(), "left".into()],
                outcome: "fail".into(),
                steps: 1,
                reason: "timeout: white".into(),
            }],
        }
    }

    #[test]
    fn a_prelude_is_checked_into_ended_trials() {
        let loaded = check(&file()).unwrap();
        assert_eq!(loaded.prelude.person, Seat::White);
        assert_eq!(loaded.prelude.trials[0].moves, vec![Move::Up, Move::Left]);
        assert_eq!(loaded.prelude.trials[0].timed_out, vec![Seat::White]);
    }

    #[test]
    fn bad_fields_are_named_with_their_value() {
        let mut f = file();
        f.trials[0].moves[1] = "jump".into();
        assert_eq!(check(&f).unwrap_err(), "trials[0].moves[1] = \"jump\": not a move");
        let mut f = file();
        f.trials[0].reason = "the cat".into();
        assert!(check(&f).unwrap_err().starts_with("trials[0].reason = \"the cat\""));
        let mut f = file();
        f.person = "blue".into();
        assert!(check(&f).unwrap_err().starts_with("person = \"blue\""));
    }
}
