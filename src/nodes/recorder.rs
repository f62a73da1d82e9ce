//! The recorder node (issue 4): subscribes to every topic of the registry and writes a rosbag2
//! bag as it goes. After every trial outcome, and at least every [`CHECKPOINT_PERIOD`] while
//! messages come, it checkpoints (the MCAP completed with summary and footer,
//! `metadata.yaml` rewritten), so a recorder killed mid-session leaves a complete bag with
//! everything up to its last checkpoint. After the experiment's last trial, or on SIGINT
//! (Ctrl-C) or SIGTERM, it takes what is pending, finishes the bag and exits 0.

use super::{make_node, subscription, wait_until};
use crate::bag::BagWriter;
use crate::config::{NodeConfig, RecorderParams};
use crate::error::NodeError;
use crate::interface::schema::MessageSchema;
use crate::interface::topics::{Topic, Typed};
use crate::output::provenance::Provenance;
use crate::ros_args::RosArgs;
use crate::with_message_type;
use async_signal::{Signal, Signals};
use futures::{FutureExt as _, StreamExt as _};
use ros2_client::{Node, Subscription};
use std::time::{Duration, Instant};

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

/// One recorded topic: takes what is pending into the bag.
trait Recording {
    /// Writes every pending message; returns how many.
    fn drain(&self, bag: &mut BagWriter) -> Result<usize, NodeError>;
    /// Matched writers of the topic.
    fn writers(&self, node: &Node) -> usize;
}

struct Recorded<T> {
    topic: Topic,
    sub: Subscription<T>,
}

impl<T: MessageSchema + serde::de::DeserializeOwned + 'static> Recording for Recorded<T> {
    fn drain(&self, bag: &mut BagWriter) -> Result<usize, NodeError> {
        let name = self.topic.absolute();
        let mut taken = 0;
        loop {
            match self.sub.take() {
                Ok(Some((m, _))) => {
                    bag.write(&name, now_ns(), &m).map_err(|e| NodeError::Io(e.to_string()))?;
                    taken += 1;
                }
                Ok(None) => return Ok(taken),
                // Undecodable samples cannot be stored as their type: counted in the log, skipped.
                Err(e) => log::warn!("{name}: unreadable sample not recorded: {e:?}"),
            }
        }
    }
    fn writers(&self, node: &Node) -> usize {
        self.sub.get_publisher_count(node)
    }
}

fn record(node: &mut Node, args: &RosArgs, topic: Topic) -> Result<Box<dyn Recording>, NodeError> {
    with_message_type!(topic, T => {
        let typed: Typed<T> = Typed::assume(topic);
        Ok(Box::new(Recorded { topic, sub: subscription(node, args, typed)? }) as Box<dyn Recording>)
    })
}

/// Records until the experiment's runs × trials outcomes have been seen.
pub fn run(args: &RosArgs) -> Result<(), NodeError> {
    let cfg = NodeConfig::<RecorderParams>::from_ros_args(args)?;
    let (params, exp) = (&cfg.params, &cfg.experiment.experiment);
    let (_context, mut node) = make_node(args, "recorder")?;
    let topics: Vec<(Topic, Box<dyn Recording>)> = Topic::all(exp.seats())
        .into_iter()
        .map(|t| Ok((t, record(&mut node, args, t)?)))
        .collect::<Result<_, NodeError>>()?;
    let io = |e: &dyn std::fmt::Display| NodeError::Io(e.to_string());
    let custom = Provenance::of(&cfg.experiment).bag_custom_data(Some("recorded over DDS")).map_err(|e| io(&e))?;
    let mut bag = BagWriter::create_with(&params.out, custom, params.bag).map_err(|e| io(&e))?;
    bag.checkpoint().map_err(|e| io(&e))?;
    // SIGINT (Ctrl-C) and SIGTERM end the recording cleanly, with nothing received lost.
    let mut signals = Signals::new([Signal::Int, Signal::Term]).map_err(|e| io(&e))?;
    let executor = smol::Executor::new();
    super::spin(&executor, &mut node, args)?;
    // A resumed session plays only the trials after its prelude (decision 0020).
    let replayed = super::prelude::replayed_trials(params.resume_from.as_deref())?;
    let expected = (exp.runs * exp.trials).saturating_sub(replayed);
    smol::block_on(executor.run(async {
        let stopped = std::cell::Cell::new(None);
        let appeared = wait_until(params.discovery_timeout, || {
            stopped.set(stopped.get().or_else(|| stop_signal(&mut signals)));
            stopped.get().is_some() || topics.iter().any(|(t, r)| *t == Topic::State && r.writers(&node) >= 1)
        })
        .await;
        if let Some(sig) = stopped.get() {
            log::warn!("{sig} before any world appeared: finishing an empty bag");
            return Ok(());
        }
        if !appeared {
            return Err(NodeError::Timeout(format!("no world publishing within {:?}", params.discovery_timeout)));
        }
        log::info!("recording {} ({} trials) into {}", exp.name, expected, params.out.display());
        record_session(&topics, &mut bag, expected, &mut signals).await
    }))?;
    bag.finish().map_err(|e| io(&e))?;
    log::info!("bag finished: {}", params.out.display());
    Ok(())
}

/// Takes everything pending from every topic: (anything taken, outcomes taken).
fn drain_all(topics: &[(Topic, Box<dyn Recording>)], bag: &mut BagWriter) -> Result<(bool, usize), NodeError> {
    let (mut any, mut outcomes) = (false, 0);
    for (topic, rec) in topics {
        let n = rec.drain(bag)?;
        any |= n > 0;
        if *topic == Topic::Outcome {
            outcomes += n;
        }
    }
    Ok((any, outcomes))
}

async fn record_session(
    topics: &[(Topic, Box<dyn Recording>)],
    bag: &mut BagWriter,
    expected: usize,
    signals: &mut Signals,
) -> Result<(), NodeError> {
    let io = |e: &dyn std::fmt::Display| NodeError::Io(e.to_string());
    let mut seen = 0;
    let mut last_checkpoint = Instant::now();
    while seen < expected {
        if let Some(sig) = stop_signal(signals) {
            drain_all(topics, bag)?;
            log::warn!("{sig} after {seen} of {expected} trials: finishing the bag with everything received");
            return Ok(());
        }
        let (any, outcomes) = drain_all(topics, bag)?;
        seen += outcomes;
        if outcomes > 0 || (bag.pending_bytes() > 0 && last_checkpoint.elapsed() >= CHECKPOINT_PERIOD) {
            bag.checkpoint().map_err(|e| io(&e))?;
            last_checkpoint = Instant::now();
        }
        if !any {
            smol::Timer::after(Duration::from_micros(500)).await;
        }
    }
    // Topics are not ordered with each other: the last states, actions, poses and diagnostics
    // may arrive after the final outcome (at replay speed, many of them; a repaired sample).
    // Keep taking every topic for twice the delivery grace.
    let until = Instant::now() + 2 * super::DELIVERY_GRACE;
    while Instant::now() < until {
        let (any, _) = drain_all(topics, bag)?;
        if !any {
            smol::Timer::after(Duration::from_millis(5)).await;
        }
    }
    drain_all(topics, bag)?;
    Ok(())
}
