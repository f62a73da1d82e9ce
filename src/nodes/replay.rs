//! `replay BAG` (issue 4, decision 0014). Two modes:
//! - **republish**: every message of the selected topics, at its recorded timing scaled by
//!   `speed` (or as fast as possible), with its recorded content (stamps included), as
//!   `ros2 bag play` does;
//! - **seat**: one recorded participant's actions, played into a live world as that seat. The
//!   node answers each `WorldState` with the recorded action of the same run, trial and step
//!   (a wait where none was recorded), so a recorded partner plays against new agents.

use super::{default_qos, latched_qos, make_node, now_stamp, publisher, subscription, topic, topics, TopicQos};
use crate::bag::read::{read_messages, RawMessage};
use crate::bag::seat_script::SeatScript;
use crate::config::{self, RawParams};
use crate::dyad::Experiment;
use crate::error::NodeError;
use crate::interface::msgs::Expectation;
use crate::interface::std_types::{MarkerArray, PoseStamped, StdString, TypeName};
use crate::interface::{decode, AgentAction, AgentDiagnostics, MazeLayout, TrialOutcome, WorldState};
use crate::maze::Seat;
use crate::ros_args::RosArgs;
use ros2_client::qos::History;
use ros2_client::Node;
use serde::de::DeserializeOwned;
use serde::Serialize;
use std::collections::BTreeSet;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// Replay pace.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Speed {
    /// Recorded intervals divided by this factor (> 0).
    Factor(f64),
    /// No waiting between messages.
    Max,
}

impl std::str::FromStr for Speed {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        if s == "max" {
            return Ok(Speed::Max);
        }
        match s.parse::<f64>() {
            Ok(f) if f.is_finite() && f > 0.0 => Ok(Speed::Factor(f)),
            _ => Err(format!("speed {s:?}: expected a positive factor (1 = recorded timing) or max")),
        }
    }
}

/// What to replay.
#[derive(Debug, Clone)]
pub struct ReplayOptions {
    /// Bag directory.
    pub bag: PathBuf,
    /// Pace of the republish mode.
    pub speed: Speed,
    /// Topics to republish (empty: all).
    pub topics: Vec<String>,
    /// Play this seat's recorded actions into a live world instead of republishing.
    pub seat: Option<Seat>,
    /// Republish only once every selected topic has this many matched readers.
    pub readers: usize,
    /// How long to wait for readers, or for the live world.
    pub discovery_timeout: Duration,
}

/// What a replay did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ReplayReport {
    /// Messages published.
    pub published: usize,
    /// Recorded messages that could not be republished (undecodable or of an unknown type).
    pub skipped: usize,
    /// Seat mode: steps answered with a recorded action, and with a wait.
    pub answered: (usize, usize),
    /// Seat mode: trial outcomes seen.
    pub outcomes: usize,
}

/// The messages of the selected topics; a topic not in the bag is an error naming it.
pub fn select<'a>(
    messages: &'a [RawMessage],
    wanted: &[String],
    bag: &std::path::Path,
) -> Result<Vec<&'a RawMessage>, NodeError> {
    let present: BTreeSet<&str> = messages.iter().map(RawMessage::topic).collect();
    if let Some(missing) = wanted.iter().find(|t| !present.contains(t.as_str())) {
        let list: Vec<&str> = present.into_iter().collect();
        return Err(NodeError::Setup(format!(
            "--topics {missing}: not in {} (it has {})",
            bag.display(),
            list.join(", ")
        )));
    }
    Ok(messages.iter().filter(|m| wanted.is_empty() || wanted.iter().any(|t| t == m.topic())).collect())
}

/// Replays `opts.bag`.
pub fn run(opts: &ReplayOptions, args: &RosArgs) -> Result<ReplayReport, NodeError> {
    let bag = read_messages(&opts.bag).map_err(|e| NodeError::Io(e.to_string()))?;
    if bag.truncated {
        log::warn!(
            "{}: the last record is incomplete; replaying the {} messages before it",
            opts.bag.display(),
            bag.messages.len()
        );
    }
    match opts.seat {
        Some(seat) => {
            let script = SeatScript::from_messages(&bag.messages, seat);
            if script.is_empty() {
                return Err(NodeError::Setup(format!(
                    "--seat {}: {} holds no actions of that seat",
                    seat.name(),
                    opts.bag.display()
                )));
            }
            if script.rejected > 0 {
                log::warn!(
                    "{} recorded actions of {} were malformed or conflicting and are ignored",
                    script.rejected,
                    seat.name()
                );
            }
            if script.corrected > 0 {
                log::warn!(
                    "{} steps of {} take the move the recorded world applied, not the first action on the wire",
                    script.corrected,
                    seat.name()
                );
            }
            play_seat(&script, (&bag.raw, &bag.experiment), opts, args)
        }
        None => republish(&select(&bag.messages, &opts.topics, &opts.bag)?, opts, args),
    }
}

/// A publisher that takes recorded CDR bytes.
trait Republish {
    fn send(&self, data: &[u8]) -> Result<(), String>;
    fn readers(&self, node: &Node) -> usize;
}

struct Typed<T: Serialize>(ros2_client::Publisher<T>);

impl<T: Serialize + DeserializeOwned + std::fmt::Debug> Republish for Typed<T> {
    fn send(&self, data: &[u8]) -> Result<(), String> {
        // Decoding first: a corrupt record is skipped, never forwarded.
        let msg: T = decode(data).map_err(|e| e.to_string())?;
        self.0.publish(msg).map_err(|e| format!("{e:?}"))
    }
    fn readers(&self, node: &Node) -> usize {
        self.0.get_subscription_count(node)
    }
}

const LATCHED: [&str; 3] = [topics::LAYOUT, topics::MARKERS, topics::PARAMETERS];

fn typed<T: TypeName + Serialize + DeserializeOwned + std::fmt::Debug + 'static>(
    node: &mut Node,
    args: &RosArgs,
    name: &str,
) -> Result<Box<dyn Republish>, NodeError> {
    let base = if LATCHED.iter().any(|l| name.ends_with(l)) { latched_qos() } else { default_qos() };
    // A deep writer history, so a fast replay cannot drop a sample before it is acknowledged.
    let qos = base.history(History::KeepLast { depth: 4096 });
    let t = topic::<T>(node, args, name, &qos)?;
    Ok(Box::new(Typed(node.create_publisher::<T>(&t, Some(qos)).map_err(|e| NodeError::Io(e.to_string()))?)))
}

fn publisher_for(
    node: &mut Node,
    args: &RosArgs,
    name: &str,
    type_name: &str,
) -> Result<Option<Box<dyn Republish>>, NodeError> {
    macro_rules! by_type {
        ($($t:ty),*) => {
            $(if type_name == <$t as TypeName>::ros_type() {
                return typed::<$t>(node, args, name).map(Some);
            })*
        };
    }
    by_type!(MazeLayout, WorldState, AgentAction, AgentDiagnostics, TrialOutcome, PoseStamped, MarkerArray, StdString);
    Ok(None)
}

fn republish(messages: &[&RawMessage], opts: &ReplayOptions, args: &RosArgs) -> Result<ReplayReport, NodeError> {
    let (_context, mut node) = make_node(args, "bag_replay")?;
    let io = |e: &dyn std::fmt::Display| NodeError::Io(e.to_string());
    let mut publishers: std::collections::BTreeMap<String, Option<Box<dyn Republish>>> = Default::default();
    for m in messages {
        if !publishers.contains_key(m.topic()) {
            let p = publisher_for(&mut node, args, m.topic(), &m.channel.type_name)?;
            if p.is_none() {
                log::warn!("{}: type {:?} is not one this package knows; not replayed", m.topic(), m.channel.type_name);
            }
            publishers.insert(m.topic().to_string(), p);
        }
    }
    let executor = smol::Executor::new();
    executor.spawn(node.spinner().map_err(|e| io(&e))?.spin()).detach();
    let mut report = ReplayReport::default();
    smol::block_on(executor.run(async {
        let deadline = Instant::now() + opts.discovery_timeout;
        while publishers.values().flatten().any(|p| p.readers(&node) < opts.readers) {
            if Instant::now() > deadline {
                return Err(NodeError::Timeout(format!(
                    "fewer than {} readers on some topic after {:?}",
                    opts.readers, opts.discovery_timeout
                )));
            }
            smol::Timer::after(Duration::from_millis(10)).await;
        }
        let t0 = messages.first().map_or(0, |m| m.log_time);
        let start = Instant::now();
        log::info!("replaying {} messages on {} topics from {}", messages.len(), publishers.len(), opts.bag.display());
        for m in messages {
            if let Speed::Factor(f) = opts.speed {
                let offset = Duration::from_nanos(m.log_time.saturating_sub(t0)).div_f64(f);
                smol::Timer::at(start + offset).await;
            }
            match publishers.get(m.topic()).and_then(Option::as_ref) {
                Some(p) => match p.send(&m.data) {
                    Ok(()) => report.published += 1,
                    Err(e) => {
                        report.skipped += 1;
                        if report.skipped <= 10 {
                            log::warn!("{}: recorded message not replayed: {e}", m.topic());
                        }
                    }
                },
                None => report.skipped += 1,
            }
        }
        super::linger_for_delivery().await;
        Ok(())
    }))?;
    Ok(report)
}

/// The live world's experiment, from its latched `world/parameters`.
fn live_experiment(text: &str) -> Result<(RawParams, usize), String> {
    let v: serde_json::Value = serde_json::from_str(text).map_err(|e| e.to_string())?;
    let raw: RawParams = serde_json::from_value(v["config"].clone()).map_err(|e| format!("config: {e}"))?;
    let exp = config::validate(std::path::Path::new("world/parameters"), &raw).map_err(|e| e.to_string())?;
    let runs = v["runs"].as_u64().unwrap_or(raw.runs as u64) as usize;
    Ok((raw, runs * exp.trials))
}

fn play_seat(
    script: &SeatScript,
    (recorded, recorded_exp): (&RawParams, &Experiment),
    opts: &ReplayOptions,
    args: &RosArgs,
) -> Result<ReplayReport, NodeError> {
    let seat = script.seat();
    let (_context, mut node) = make_node(args, &format!("{}_replay", seat.name()))?;
    let io = |e: &dyn std::fmt::Display| NodeError::Io(e.to_string());
    let state_sub = subscription::<WorldState>(&mut node, args, topics::STATE, TopicQos::Default)?;
    let outcome_sub = subscription::<TrialOutcome>(&mut node, args, topics::OUTCOME, TopicQos::Default)?;
    let params_sub = subscription::<StdString>(&mut node, args, topics::PARAMETERS, TopicQos::Latched)?;
    let action_pub = publisher::<AgentAction>(&mut node, args, topics::ACTION, TopicQos::Default)?;
    let executor = smol::Executor::new();
    executor.spawn(node.spinner().map_err(|e| io(&e))?.spin()).detach();
    let mut report = ReplayReport::default();
    smol::block_on(executor.run(async {
        let deadline = Instant::now() + opts.discovery_timeout;
        while action_pub.get_subscription_count(&node) < 1 || state_sub.get_publisher_count(&node) < 1 {
            if Instant::now() > deadline {
                return Err(NodeError::Timeout(format!("no world node matched within {:?}", opts.discovery_timeout)));
            }
            smol::Timer::after(Duration::from_millis(10)).await;
        }
        // The live session's size and maze: from the world's latched parameters.
        let live = loop {
            if let Ok(Some((p, _))) = params_sub.take() {
                break Some(p.data);
            }
            if Instant::now() > deadline {
                break None;
            }
            smol::Timer::after(Duration::from_millis(10)).await;
        };
        let recorded_trials = recorded.runs * recorded_exp.trials;
        let expected = match live.as_deref().map(live_experiment) {
            Some(Ok((raw, n))) => {
                if raw.maze != recorded.maze {
                    return Err(NodeError::Setup(format!(
                        "the live world's maze differs from the one in {}: recorded moves would mean nothing there",
                        opts.bag.display()
                    )));
                }
                n
            }
            Some(Err(e)) => return Err(NodeError::Setup(format!("world/parameters: {e}"))),
            None => {
                log::warn!(
                    "no world/parameters within {:?}; playing the bag's {recorded_trials} trials",
                    opts.discovery_timeout
                );
                recorded_trials
            }
        };
        log::info!("playing {} recorded actions of {} for {expected} trials", script.len(), seat.name());
        let names: Vec<String> = Seat::BOTH.iter().map(|s| s.name().to_string()).collect();
        let n_cells = recorded_exp.maze.grid.n_cells();
        let mut answered: BTreeSet<(u32, u32, u32)> = BTreeSet::new();
        let mut outcomes: BTreeSet<(u32, u32)> = BTreeSet::new();
        let mut rejected = 0usize;
        while outcomes.len() < expected {
            enum Got {
                State(WorldState),
                Outcome(TrialOutcome),
                Idle,
            }
            let got = smol::future::or(
                smol::future::or(async { state_sub.async_take().await.map(|(m, _)| Got::State(m)) }, async {
                    outcome_sub.async_take().await.map(|(m, _)| Got::Outcome(m))
                }),
                async {
                    smol::Timer::after(Duration::from_secs(1)).await;
                    Ok(Got::Idle)
                },
            )
            .await;
            match got {
                Ok(Got::State(s)) => {
                    let expect = Expectation { agents: &names, n_cells, run: s.run, trial: s.trial, step: s.step };
                    if let Err(e) = s.validate(&expect) {
                        rejected += 1;
                        if rejected <= 10 {
                            log::warn!("rejected world state: {e}");
                        }
                        continue;
                    }
                    if !answered.insert((s.run, s.trial, s.step)) {
                        continue; // a repeated state: answered already
                    }
                    let answer = script.answer(&s, now_stamp());
                    action_pub.publish(answer.action).map_err(|e| io(&format!("{e:?}")))?;
                    if answer.recorded {
                        report.answered.0 += 1;
                    } else {
                        report.answered.1 += 1;
                    }
                }
                Ok(Got::Outcome(o)) => {
                    if outcomes.insert((o.run, o.trial)) {
                        log::info!("run {} trial {}: {} after {} steps", o.run, o.trial, o.outcome, o.steps);
                    }
                }
                Ok(Got::Idle) => {
                    if state_sub.get_publisher_count(&node) == 0 {
                        return Err(NodeError::Timeout(format!(
                            "the world went away after {} of {expected} trials",
                            outcomes.len()
                        )));
                    }
                }
                Err(e) => {
                    rejected += 1;
                    if rejected <= 10 {
                        log::warn!("unreadable message: {e:?}");
                    }
                }
            }
        }
        report.outcomes = outcomes.len();
        super::linger_for_delivery().await;
        Ok(())
    }))?;
    Ok(report)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn raw(topic: &str) -> RawMessage {
        let channel = std::sync::Arc::new(crate::bag::read::ChannelInfo { topic: topic.into(), ..Default::default() });
        RawMessage { channel, log_time: 0, data: Vec::new() }
    }

    #[test]
    fn speed_parses_factors_and_max_and_names_bad_values() {
        assert_eq!("2.5".parse::<Speed>(), Ok(Speed::Factor(2.5)));
        assert_eq!("max".parse::<Speed>(), Ok(Speed::Max));
        for bad in ["0", "-1", "inf", "fast"] {
            let e = bad.parse::<Speed>().unwrap_err();
            assert!(e.contains(bad), "{e}");
        }
    }

    #[test]
    fn topic_selection_keeps_order_and_rejects_topics_not_in_the_bag() {
        let msgs = [raw("/a"), raw("/b"), raw("/a"), raw("/c")];
        let bag = std::path::Path::new("some/bag");
        assert_eq!(select(&msgs, &[], bag).unwrap().len(), 4);
        let picked: Vec<&str> =
            select(&msgs, &["/a".into(), "/c".into()], bag).unwrap().iter().map(|m| m.topic()).collect();
        assert_eq!(picked, ["/a", "/a", "/c"]);
        let e = select(&msgs, &["/nope".into()], bag).unwrap_err().to_string();
        assert!(e.contains("/nope") && e.contains("some/bag") && e.contains("/a, /b, /c"), "{e}");
    }
}
