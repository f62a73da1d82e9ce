//! A session's folder: `blocks/NN_condition/attempt_K/` holds what each attempt's nodes wrote
//! (`world/`, `bag/`, `responses.csv`, `logs/`, `prelude.json` when resumed); `trials.csv` and
//! `responses.csv` at the top are rebuilt from them after every attempt, with the block, the
//! condition and the attempt in front. Nothing an attempt wrote is changed or removed.

use anyhow::{anyhow, Context as _};
use interactive_inference::nodes::prelude::{PreludeFile, PreludeTrial};
use interactive_inference::nodes::responses::RESPONSES_HEADER;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// An outcome row of a world's `outcomes.csv`.
#[derive(Debug, Clone)]
pub struct Outcome {
    run: u32,
    trial: u32,
    outcome: String,
    steps: usize,
    reason: String,
}

/// A row of a participant node's `responses.csv`, as text, with its trial and step.
#[derive(Debug, Clone)]
struct Response {
    key: (u32, u32),
    step: usize,
    r#move: String,
    line: String,
}

/// The attempt folders of a block, in order.
pub fn attempts(block: &Path) -> anyhow::Result<Vec<PathBuf>> {
    let mut found: Vec<(u32, PathBuf)> = Vec::new();
    if block.is_dir() {
        for entry in std::fs::read_dir(block).with_context(|| format!("{}", block.display()))? {
            let path = entry?.path();
            let n = path.file_name().and_then(|n| n.to_str()).and_then(|n| n.strip_prefix("attempt_"));
            if let Some(n) = n.and_then(|n| n.parse().ok()) {
                found.push((n, path));
            }
        }
    }
    found.sort();
    Ok(found.into_iter().map(|(_, p)| p).collect())
}

fn read_csv(path: &Path) -> anyhow::Result<Vec<Vec<String>>> {
    if !path.exists() {
        return Ok(Vec::new());
    }
    let text = std::fs::read_to_string(path).with_context(|| format!("{}", path.display()))?;
    Ok(text.lines().skip(1).filter(|l| !l.is_empty()).map(|l| l.split(',').map(str::to_string).collect()).collect())
}

/// The outcomes an attempt's world recorded.
pub fn outcomes(attempt: &Path) -> anyhow::Result<Vec<Outcome>> {
    let path = attempt.join("world/outcomes.csv");
    read_csv(&path)?
        .into_iter()
        .enumerate()
        .map(|(i, f)| {
            let bad = || anyhow!("{} line {}: not `run,trial,outcome,steps,reason`", path.display(), i + 2);
            let num = |s: &String| s.parse().map_err(|_| bad());
            match f.as_slice() {
                [run, trial, outcome, steps, reason] => Ok(Outcome {
                    run: num(run)?,
                    trial: num(trial)?,
                    outcome: outcome.clone(),
                    steps: steps.parse().map_err(|_| bad())?,
                    reason: reason.clone(),
                }),
                _ => Err(bad()),
            }
        })
        .collect()
}

fn responses(attempt: &Path) -> anyhow::Result<Vec<Response>> {
    let path = attempt.join("responses.csv");
    if !path.exists() {
        return Ok(Vec::new());
    }
    let text = std::fs::read_to_string(&path).with_context(|| format!("{}", path.display()))?;
    text.lines()
        .skip(1)
        .filter(|l| !l.is_empty())
        .enumerate()
        .map(|(i, line)| {
            let f: Vec<&str> = line.split(',').collect();
            let bad = || anyhow!("{} line {}: not a responses row", path.display(), i + 2);
            let [run, trial, step, _seat, r#move, ..] = f.as_slice() else { return Err(bad()) };
            Ok(Response {
                key: (run.parse().map_err(|_| bad())?, trial.parse().map_err(|_| bad())?),
                step: step.parse().map_err(|_| bad())?,
                r#move: (*r#move).to_string(),
                line: line.to_string(),
            })
        })
        .collect()
}

/// Whether the world took a response row: its trial ended in the same attempt, at or before
/// its last step, or it answered the step that timed out another seat.
fn taken(r: &Response, ended: Option<&Outcome>, person: &str) -> bool {
    ended.is_some_and(|o| {
        let timed_out_others = o.reason.strip_prefix("timeout: ").is_some_and(|s| !s.split(", ").any(|x| x == person));
        r.step <= o.steps || (r.step == o.steps + 1 && timed_out_others)
    })
}

/// The prelude of a block from its attempts so far: every trial that ended, with the moves the
/// world took.
pub fn prelude(attempts: &[PathBuf], person: &str, agent_partner: &str) -> anyhow::Result<PreludeFile> {
    let mut trials = Vec::new();
    for attempt in attempts {
        let rows = responses(attempt)?;
        for o in outcomes(attempt)? {
            let mut moves: Vec<&Response> = rows.iter().filter(|r| r.key == (o.run, o.trial)).collect();
            moves.sort_by_key(|r| r.step);
            let moves = moves.iter().filter(|r| taken(r, Some(&o), person)).map(|r| r.r#move.clone()).collect();
            trials.push(PreludeTrial {
                run: o.run,
                trial: o.trial,
                moves,
                outcome: o.outcome.clone(),
                steps: o.steps,
                reason: o.reason.clone(),
            });
        }
    }
    Ok(PreludeFile { person: person.to_string(), agent_partner: agent_partner.to_string(), trials })
}

/// Trials ended in a block so far.
pub fn ended_trials(attempts: &[PathBuf]) -> anyhow::Result<usize> {
    attempts.iter().map(|a| outcomes(a).map(|o| o.len())).sum()
}

/// The block's folder name and its condition's name, for the session tables.
pub struct BlockFolder<'a> {
    /// 1-based.
    pub index: usize,
    /// The condition's name.
    pub condition: &'a str,
    /// `blocks/NN_condition`.
    pub path: PathBuf,
}

/// Rebuilds the session's `trials.csv` and `responses.csv` from every attempt of `blocks`,
/// writing under temporary names and renaming last.
pub fn assemble(session: &Path, blocks: &[BlockFolder<'_>], person: &str) -> anyhow::Result<()> {
    let mut trials_header = String::new();
    let (mut trials, mut rows) = (String::new(), String::new());
    for block in blocks {
        for attempt in attempts(&block.path)? {
            let n = attempt.file_name().and_then(|n| n.to_str()).and_then(|n| n.strip_prefix("attempt_")).unwrap_or("");
            let front = format!("{},{},{n}", block.index, block.condition);
            let (header, lines) = trial_rows(&attempt)?;
            if let Some(h) = header {
                trials_header = format!("block,condition,attempt,row_from,{h}\n");
            }
            lines.iter().for_each(|(from, l)| trials.push_str(&format!("{front},{from},{l}\n")));
            let ended: BTreeMap<(u32, u32), Outcome> =
                outcomes(&attempt)?.into_iter().map(|o| ((o.run, o.trial), o)).collect();
            for r in responses(&attempt)? {
                let taken = u8::from(taken(&r, ended.get(&r.key), person));
                rows.push_str(&format!("{front},{taken},{}\n", r.line));
            }
        }
    }
    write_atomic(&session.join("trials.csv"), &(trials_header + &trials))?;
    write_atomic(&session.join("responses.csv"), &(format!("block,condition,attempt,taken,{RESPONSES_HEADER}") + &rows))
}

/// A `trials.csv` row and where it came from (`world` or `bag`).
type SourcedRow = (&'static str, String);

/// An attempt's `trials.csv` rows: the world's, and for a trial the world ended but had no
/// row for yet when it was killed (it waits for the agents' diagnostics), the row the bag's
/// messages give (`bag::read_bag`, as `analyze` computes it).
fn trial_rows(attempt: &Path) -> anyhow::Result<(Option<String>, Vec<SourcedRow>)> {
    let path = attempt.join("world/trials.csv");
    if !path.exists() {
        return Ok((None, Vec::new()));
    }
    let text = std::fs::read_to_string(&path).with_context(|| format!("{}", path.display()))?;
    let mut lines = text.lines();
    let header = lines.next().map(str::to_string);
    let key = |l: &str| {
        let mut f = l.split(',');
        (f.next().map(str::to_string), f.next().map(str::to_string))
    };
    let mut rows: BTreeMap<(u32, u32), SourcedRow> = BTreeMap::new();
    for l in lines.filter(|l| !l.is_empty()) {
        if let (Some(Ok(run)), Some(Ok(trial))) = (key(l).0.map(|r| r.parse()), key(l).1.map(|t| t.parse())) {
            rows.insert((run, trial), ("world", l.to_string()));
        }
    }
    let missing: Vec<(u32, u32)> =
        outcomes(attempt)?.iter().map(|o| (o.run, o.trial)).filter(|k| !rows.contains_key(k)).collect();
    if !missing.is_empty() {
        match interactive_inference::bag::read_bag(&attempt.join("bag")) {
            Ok(bag) => {
                for l in bag.trials_csv.lines().skip(1) {
                    if let (Some(Ok(run)), Some(Ok(trial))) = (key(l).0.map(|r| r.parse()), key(l).1.map(|t| t.parse()))
                    {
                        if missing.contains(&(run, trial)) {
                            rows.insert((run, trial), ("bag", l.to_string()));
                        }
                    }
                }
            }
            Err(e) => log::warn!("{}: {e}; trials {missing:?} have no row", attempt.display()),
        }
    }
    Ok((header, rows.into_values().collect()))
}

/// Writes `path` through a temporary file in the same folder, renamed over it.
pub fn write_atomic(path: &Path, text: &str) -> anyhow::Result<()> {
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, text).with_context(|| format!("{}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("{}", path.display()))
}
