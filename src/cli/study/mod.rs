//! `interactive_inference study`: runs a participant's session of a study (issue 10, decision
//! 0020). Each block launches the recorder, the world, the agent, the participant node and the
//! live view with the block's condition; a block that stops early (a crash, a kill) ends the session with
//! status 2, and `--resume` replays what was recorded and goes on at the next trial.

mod folder;
mod launch;

use anyhow::{anyhow, bail, Context as _};
use folder::{write_atomic, BlockFolder};
use interactive_inference::config::ParamTree;
use interactive_inference::study::{self, Block, SessionPlan, StudyConfig};
use launch::NodeSpec;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{SystemTime, UNIX_EPOCH};

/// How the agents play with a person: re-planning at every step (decision 0012).
const AGENT_PARTNER: &str = "external";

/// How long the nodes wait for each other, and the world for the person to finish reading.
const DISCOVERY_SECONDS: u32 = 600;

/// `study` arguments.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The study file (see config/studies/example.yaml).
    #[arg(long)]
    config: PathBuf,
    /// The participant's id, ending in their number (P07): the number picks the condition order.
    #[arg(long)]
    participant: String,
    /// The study's folder: the session is written to OUT/ID.
    #[arg(long)]
    out: PathBuf,
    /// Go on with the participant's session at the next trial (after a crash or a stop).
    #[arg(long)]
    resume: bool,
}

/// Runs (or resumes) the session.
pub fn run(a: Args) -> anyhow::Result<ExitCode> {
    let study = StudyConfig::load(&a.config)?;
    let plan = study::plan(&study, &a.participant)?;
    let params: Vec<Vec<String>> = plan.blocks.iter().map(|b| block_params(&study, b)).collect();
    for (block, p) in plan.blocks.iter().zip(&params) {
        check_block(&study, block, p)?;
    }
    let session = a.out.join(&a.participant);
    let mut manifest = open_session(&session, &a, &study, &plan)?;
    let bins = launch::bin_dir()?;
    let folders: Vec<BlockFolder<'_>> = plan
        .blocks
        .iter()
        .map(|b| BlockFolder {
            index: b.index,
            condition: &study.conditions[b.condition].name,
            path: session.join("blocks").join(&b.folder),
        })
        .collect();
    let person = study.person.name();
    for ((block, common), folder) in plan.blocks.iter().zip(&params).zip(&folders) {
        let previous = folder::attempts(&folder.path)?;
        let ended = folder::ended_trials(&previous)?;
        if ended >= study.trials_per_block as usize {
            continue;
        }
        let attempt = folder.path.join(format!("attempt_{}", previous.len() + 1));
        std::fs::create_dir_all(&attempt).with_context(|| format!("{}", attempt.display()))?;
        let practice = if block.index == 1 && previous.is_empty() { study.practice_trials } else { 0 };
        let mut nodes = node_specs(&study, &attempt, practice);
        if let Some(person) = nodes.iter_mut().find(|n| n.binary == "participant_node") {
            person.params.push(param("block_title", &format!("Block {} of {}", block.index, plan.blocks.len())));
            person.params.push(format!("more_blocks:={}", block.index < plan.blocks.len()));
        }
        if ended > 0 {
            let prelude = folder::prelude(&previous, person, AGENT_PARTNER)?;
            let path = attempt.join("prelude.json");
            write_atomic(&path, &serde_json::to_string_pretty(&prelude)?)?;
            for n in nodes.iter_mut() {
                n.params.push(param("resume_from", &path.display().to_string()));
            }
        }
        let condition = folder.condition;
        outln!(
            "block {} of {} ({condition}): trials {}..={}",
            block.index,
            plan.blocks.len(),
            ended + 1,
            study.trials_per_block
        )?;
        let mut record = json!({ "block": block.index, "attempt": previous.len() + 1,
            "started_unix_ms": unix_ms(), "resumed_after_trials": ended });
        push_attempt(&mut manifest, &record, &session)?;
        let page_line = |line: &str| {
            let _ = outln!("block {} ({condition}): {line}", block.index);
        };
        let end = launch::run_attempt(&bins, (&study.experiment, common), &nodes, &attempt.join("logs"), &page_line)?;
        folder::assemble(&session, &folders, person)?;
        let now_ended = folder::ended_trials(&folder::attempts(&folder.path)?)?;
        record["ended_unix_ms"] = json!(unix_ms());
        record["trials_ended"] = json!(now_ended);
        record["nodes"] = end.statuses.iter().map(|(b, s)| (b.to_string(), json!(s.to_string()))).collect();
        replace_last_attempt(&mut manifest, record, &session)?;
        if now_ended < study.trials_per_block as usize {
            let why = end.failed.map_or("the nodes stopped".to_string(), |b| format!("{b} failed"));
            outln!(
                "block {} stopped after {now_ended} of {} trials ({why}; logs in {}).\nContinue with: --resume",
                block.index,
                study.trials_per_block,
                attempt.join("logs").display()
            )?;
            return Ok(ExitCode::from(2));
        }
    }
    manifest["ended_unix_ms"] = json!(unix_ms());
    manifest["complete"] = json!(true);
    write_atomic(&session.join("manifest.json"), &serde_json::to_string_pretty(&manifest)?)?;
    outln!("session complete: {}", session.display())?;
    Ok(ExitCode::SUCCESS)
}

/// `name:=value` with the value as a YAML single-quoted string (a path may hold `:` or `#`).
fn param(name: &str, value: &str) -> String {
    format!("{name}:='{}'", value.replace('\'', "''"))
}

/// The experiment parameters of a block, common to its nodes.
fn block_params(study: &StudyConfig, block: &Block) -> Vec<String> {
    let condition = &study.conditions[block.condition];
    let mut p = vec![
        format!("experiment:={}_{}", study.name, condition.name),
        "runs:=1".to_string(),
        format!("trials:={}", study.trials_per_block),
        format!("seed:={}", block.seed),
        format!("step_timeout:={}", study.step_timeout),
    ];
    p.extend(condition.set.iter().map(|(k, v)| format!("{k}:={v}")));
    p
}

/// Parses the block's experiment as the nodes will, so that a bad condition stops the study
/// before anything starts.
fn check_block(study: &StudyConfig, block: &Block, params: &[String]) -> anyhow::Result<()> {
    let condition = &study.conditions[block.condition].name;
    let context = || format!("{}: condition `{condition}` (block {})", study.file.display(), block.index);
    let mut tree = ParamTree::load(&study.experiment).with_context(context)?;
    for p in params.iter().filter(|p| !p.starts_with("step_timeout:=")) {
        let (name, value) = p.split_once(":=").ok_or_else(|| anyhow!("{p}: not name:=value"))?;
        tree.set(name, value, format!("-p {p}")).with_context(context)?;
    }
    let exp = tree.experiment().with_context(context)?.experiment;
    if !exp.seats().contains(&study.person) {
        bail!("{}: the person's seat {} is not in the experiment", context(), study.person);
    }
    Ok(())
}

fn node_specs(study: &StudyConfig, attempt: &Path, practice: u32) -> Vec<NodeSpec> {
    let path = |p: &str| attempt.join(p).display().to_string();
    // The recorder and the live view read every topic: the nodes wait for them to match.
    let observers = 1 + usize::from(study.live_view_port.is_some());
    let waits = [format!("discovery_timeout:={DISCOVERY_SECONDS}"), format!("observers:={observers}")];
    // Longer than a step's limit and the pause between trials: silence then means a crash.
    let world_timeout = format!("world_timeout:={}", study.step_timeout + study.pause_between_trials + 30.0);
    let agent_seat = study.person.other().name();
    let mut nodes = vec![
        NodeSpec { binary: "recorder_node", params: vec![param("out", &path("bag")), waits[0].clone()] },
        NodeSpec { binary: "world_node", params: [vec![param("out", &path("world"))], waits.to_vec()].concat() },
        NodeSpec {
            binary: "agent_node",
            params: [
                vec![format!("seat:={agent_seat}"), format!("partner:={AGENT_PARTNER}"), world_timeout.clone()],
                waits.to_vec(),
            ]
            .concat(),
        },
        NodeSpec {
            binary: "participant_node",
            params: [
                vec![
                    format!("seat:={}", study.person.name()),
                    format!("http_port:={}", study.http_port),
                    format!("practice_trials:={practice}"),
                    format!("result_shown:={}", study.pause_between_trials),
                    param("responses", &path("responses.csv")),
                    world_timeout,
                ],
                waits.to_vec(),
            ]
            .concat(),
        },
    ];
    if let Some(port) = study.live_view_port {
        nodes.push(NodeSpec { binary: "live_view_node", params: vec![format!("port:={port}"), waits[0].clone()] });
    }
    nodes
}

fn unix_ms() -> u64 {
    SystemTime::now().duration_since(UNIX_EPOCH).map(|d| d.as_millis() as u64).unwrap_or_default()
}

/// A new session's manifest, or the existing one when resuming (which must be the same
/// participant, study file and plan).
fn open_session(session: &Path, a: &Args, study: &StudyConfig, plan: &SessionPlan) -> anyhow::Result<Value> {
    let manifest_path = session.join("manifest.json");
    let read = |p: &Path| std::fs::read_to_string(p).with_context(|| format!("{}", p.display()));
    let study_text = read(&study.file)?;
    let order: Vec<&str> = plan.order.iter().map(|&c| study.conditions[c].name.as_str()).collect();
    if manifest_path.exists() {
        if !a.resume {
            bail!(
                "participant {} has a session in {} already: --resume to continue it, or choose another id",
                plan.participant,
                session.display()
            );
        }
        let manifest: Value = serde_json::from_str(&read(&manifest_path)?)
            .with_context(|| format!("{}: not a session manifest", manifest_path.display()))?;
        if manifest["study_file_text"] != json!(study_text) || manifest["condition_order"] != json!(order) {
            bail!(
                "{}: the session began with another study file or plan; resume it with the same study file",
                manifest_path.display()
            );
        }
        return Ok(manifest);
    }
    if a.resume {
        bail!("--resume: {} holds no session of participant {}", session.display(), plan.participant);
    }
    if session.exists() {
        bail!("{}: exists but holds no session manifest; choose another --out", session.display());
    }
    std::fs::create_dir_all(session).with_context(|| format!("{}", session.display()))?;
    let blocks: Vec<Value> = plan
        .blocks
        .iter()
        .map(|b| json!({ "index": b.index, "condition": study.conditions[b.condition].name, "seed": b.seed,
            "trials": study.trials_per_block, "parameters": block_params(study, b), "folder": format!("blocks/{}", b.folder) }))
        .collect();
    let manifest = json!({
        "study": study.name, "description": study.description,
        "study_file": study.file.display().to_string(), "study_file_text": study_text,
        "experiment_file": study.experiment.display().to_string(), "experiment_file_text": read(&study.experiment)?,
        "participant": plan.participant, "participant_number": plan.number,
        "latin_square_row": plan.square_row, "condition_order": order,
        "person_seat": study.person.name(), "agent_partner": AGENT_PARTNER, "practice_trials": study.practice_trials,
        "crate_version": env!("CARGO_PKG_VERSION"), "command": std::env::args().collect::<Vec<_>>(),
        "started_unix_ms": unix_ms(), "ended_unix_ms": null, "complete": false,
        "blocks": blocks, "attempts": [],
    });
    write_atomic(&manifest_path, &serde_json::to_string_pretty(&manifest)?)?;
    Ok(manifest)
}

fn push_attempt(manifest: &mut Value, record: &Value, session: &Path) -> anyhow::Result<()> {
    manifest["attempts"]
        .as_array_mut()
        .ok_or_else(|| anyhow!("manifest: `attempts` is not a list"))?
        .push(record.clone());
    write_atomic(&session.join("manifest.json"), &serde_json::to_string_pretty(manifest)?)
}

fn replace_last_attempt(manifest: &mut Value, record: Value, session: &Path) -> anyhow::Result<()> {
    let attempts = manifest["attempts"].as_array_mut().ok_or_else(|| anyhow!("manifest: `attempts` is not a list"))?;
    attempts.pop();
    attempts.push(record);
    write_atomic(&session.join("manifest.json"), &serde_json::to_string_pretty(manifest)?)
}
