//! The recorder node (issue 4): subscribes to every interaction topic and writes a rosbag2 bag
//! as it goes. After every trial outcome, and at least every [`CHECKPOINT_PERIOD`] while
//! messages come, it checkpoints (the MCAP completed with summary and footer,
//! `metadata.yaml` rewritten), so a recorder killed mid-session leaves a complete bag with
//! everything up to its last checkpoint. After the experiment's last trial, or on SIGINT
//! (Ctrl-C) or SIGTERM, it takes what is pending, finishes the bag and exits 0.

use super::world::split_params;
use super::{make_node, subscription, topics, TopicQos};
use crate::bag::{BagMessage, BagWriter};
use crate::error::NodeError;
use crate::interface::std_types::{MarkerArray, StdString};
use crate::interface::{AgentAction, AgentDiagnostics, MazeLayout, TrialOutcome, WorldState};
use crate::ros_args::RosArgs;
use async_signal::{Signal, Signals};
use futures::{FutureExt as _, StreamExt as _};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// Node parameters besides the experiment's.
pub const NODE_PARAMS: [&str; 2] = ["out", "discovery_timeout"];

/// Longest time recorded messages wait in memory before a checkpoint puts them on disk.
pub const CHECKPOINT_PERIOD: Duration = Duration::from_millis(500);

/// A SIGINT or SIGTERM received since the last look, if any.
fn stop_signal(signals: &mut Signals) -> Option<&'static str> {
    signals.next().now_or_never().flatten().and_then(Result::ok).map(|s| {
        if s == Signal::Int {
            "SIGINT"
        } else {
            "SIGTERM"
        }
    })
}

fn now_ns() -> u64 {
    std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos() as u64)
}

fn drain<T: BagMessage + 'static + serde::de::DeserializeOwned>(
    sub: &ros2_client::Subscription<T>,
    name: &str,
    bag: &mut BagWriter,
) -> Result<Vec<T>, NodeError> {
    let mut taken = Vec::new();
    loop {
        match sub.take() {
            Ok(Some((m, _))) => {
                bag.write(name, now_ns(), &m).map_err(|e| NodeError::Io(e.to_string()))?;
                taken.push(m);
            }
            Ok(None) => return Ok(taken),
            // Undecodable samples cannot be stored as their type: counted in the log, skipped.
            Err(e) => log::warn!("{name}: unreadable sample not recorded: {e:?}"),
        }
    }
}

/// Records until the experiment's runs × trials outcomes have been seen.
pub fn run(args: &RosArgs) -> Result<(), NodeError> {
    let (params, exp_args) = split_params(args, &NODE_PARAMS);
    let cfg = exp_args.experiment()?;
    let out = params
        .iter()
        .rev()
        .find(|(k, _)| k == "out")
        .map(|(_, v)| PathBuf::from(v))
        .ok_or_else(|| NodeError::Setup("-p out:=DIR is required (the bag directory)".into()))?;
    let discovery = super::world::seconds(&params, "discovery_timeout", 30.0)?;
    let exp = &cfg.experiment;
    let (_context, mut node) = make_node(args, "recorder")?;
    let io = |e: &dyn std::fmt::Display| NodeError::Io(e.to_string());
    let full = |t: &str| format!("/{t}");
    let layout = subscription::<MazeLayout>(&mut node, args, topics::LAYOUT, TopicQos::Latched)?;
    let markers = subscription::<MarkerArray>(&mut node, args, topics::MARKERS, TopicQos::Latched)?;
    let parameters = subscription::<StdString>(&mut node, args, topics::PARAMETERS, TopicQos::Latched)?;
    let state = subscription::<WorldState>(&mut node, args, topics::STATE, TopicQos::Default)?;
    let action = subscription::<AgentAction>(&mut node, args, topics::ACTION, TopicQos::Default)?;
    let outcome = subscription::<TrialOutcome>(&mut node, args, topics::OUTCOME, TopicQos::Default)?;
    let pose_names: Vec<String> = ["white", "grey"].iter().map(|s| topics::pose(s)).collect();
    let poses = pose_names
        .iter()
        .map(|n| subscription::<crate::interface::std_types::PoseStamped>(&mut node, args, n, TopicQos::Default))
        .collect::<Result<Vec<_>, NodeError>>()?;
    let diag_names: Vec<String> = ["white", "grey"].iter().map(|s| topics::diagnostics(s)).collect();
    let diags = diag_names
        .iter()
        .map(|n| subscription::<AgentDiagnostics>(&mut node, args, n, TopicQos::Default))
        .collect::<Result<Vec<_>, NodeError>>()?;
    let mut custom = BTreeMap::new();
    custom.insert("experiment".to_string(), exp.name.clone());
    custom.insert("seed".to_string(), cfg.raw.seed.to_string());
    custom.insert("runs".to_string(), cfg.raw.runs.to_string());
    custom.insert("crate_version".to_string(), env!("CARGO_PKG_VERSION").to_string());
    custom.insert("config".to_string(), serde_yaml::to_string(&cfg.raw).map_err(|e| io(&e))?);
    custom.insert("rng".to_string(), crate::output::manifest::RNG_DESCRIPTION.to_string());
    custom.insert("source".to_string(), "recorded over DDS".to_string());
    let mut bag = BagWriter::create(&out, custom).map_err(|e| io(&e))?;
    bag.checkpoint().map_err(|e| io(&e))?;
    // SIGINT (Ctrl-C) and SIGTERM end the recording cleanly, with nothing received lost.
    let mut signals = Signals::new([Signal::Int, Signal::Term]).map_err(|e| io(&e))?;
    let executor = smol::Executor::new();
    executor.spawn(node.spinner().map_err(|e| io(&e))?.spin()).detach();
    let expected = cfg.raw.runs * exp.trials;
    smol::block_on(executor.run(async {
        let deadline = Instant::now() + discovery;
        while state.get_publisher_count(&node) < 1 {
            if let Some(sig) = stop_signal(&mut signals) {
                log::warn!("{sig} before any world appeared: finishing an empty bag");
                return Ok(());
            }
            if Instant::now() > deadline {
                return Err(NodeError::Timeout(format!("no world publishing within {discovery:?}")));
            }
            smol::Timer::after(Duration::from_millis(10)).await;
        }
        log::info!("recording {} ({} trials) into {}", exp.name, expected, out.display());
        // Takes everything pending from every topic: (anything taken, outcomes taken).
        let drain_all = |bag: &mut BagWriter| -> Result<(bool, usize), NodeError> {
            let mut any = !drain(&layout, &full(topics::LAYOUT), bag)?.is_empty();
            any |= !drain(&markers, &full(topics::MARKERS), bag)?.is_empty();
            any |= !drain(&parameters, &full(topics::PARAMETERS), bag)?.is_empty();
            any |= !drain(&state, &full(topics::STATE), bag)?.is_empty();
            any |= !drain(&action, &full(topics::ACTION), bag)?.is_empty();
            for (sub, name) in diags.iter().zip(&diag_names) {
                any |= !drain(sub, &full(name), bag)?.is_empty();
            }
            for (sub, name) in poses.iter().zip(&pose_names) {
                any |= !drain(sub, &full(name), bag)?.is_empty();
            }
            let outcomes = drain(&outcome, &full(topics::OUTCOME), bag)?.len();
            Ok((any || outcomes > 0, outcomes))
        };
        let mut seen = 0;
        let mut last_checkpoint = Instant::now();
        while seen < expected {
            if let Some(sig) = stop_signal(&mut signals) {
                drain_all(&mut bag)?;
                log::warn!("{sig} after {seen} of {expected} trials: finishing the bag with everything received");
                return Ok(());
            }
            let (any, outcomes) = drain_all(&mut bag)?;
            seen += outcomes;
            if outcomes > 0 || (bag.pending_bytes() > 0 && last_checkpoint.elapsed() >= CHECKPOINT_PERIOD) {
                bag.checkpoint().map_err(|e| io(&e))?;
                last_checkpoint = Instant::now();
            }
            if !any {
                smol::Timer::after(Duration::from_micros(500)).await;
            }
        }
        // The agents' last diagnostics may trail the final outcome (a repaired sample).
        smol::Timer::after(2 * super::DELIVERY_GRACE).await;
        for (sub, name) in diags.iter().zip(&diag_names) {
            drain(sub, &full(name), &mut bag)?;
        }
        Ok(())
    }))?;
    bag.finish().map_err(|e| io(&e))?;
    log::info!("bag finished: {}", out.display());
    Ok(())
}
