//! `replay BAG` (issue 4, decision 0014). Two modes:
//! - **republish**: every message of the selected topics, at its recorded timing scaled by
//!   `speed` (or as fast as possible), with its recorded content (stamps included), as
//!   `ros2 bag play` does;
//! - **seat**: one recorded participant's actions, played into a live world as that seat. The
//!   node answers each `WorldState` with the recorded action of the same run, trial and step
//!   (a wait where none was recorded), so a recorded partner plays against new agents.

use super::passthrough::{self, RawCdr};
use super::{dds_topic, default_qos, latched_qos, make_node, now_stamp, publisher, subscription, wait_until};
use crate::bag::qos::{playback_offer, OfferSource};
use crate::bag::read::{read_messages, RawMessage};
use crate::bag::seat_script::SeatScript;
use crate::config::{self, RawParams};
use crate::dyad::Experiment;
use crate::error::NodeError;
use crate::interface::boundary::{self, Session};
use crate::interface::decode;
use crate::interface::topics::{self, Topic};
use crate::maze::Seat;
use crate::protocol::{SeatInput, SeatProtocol, SeatTurn};
use crate::ros_args::RosArgs;
use crate::with_message_type;
use ros2_client::qos::History;
use ros2_client::{Node, QosProfile, Subscription};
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
    if let Some((file, at)) = &bag.truncated {
        log::warn!(
            "{}: truncated at byte {at}; replaying the {} messages before it",
            file.display(),
            bag.messages.len()
        );
    }
    match opts.seat {
        Some(seat) => {
            let exp = bag.experiment.map_err(|e| NodeError::Setup(format!("--seat {seat}: {e}")))?;
            let script = SeatScript::from_messages(&bag.messages, seat, &Session::of(&exp));
            if script.is_empty() {
                return Err(NodeError::Setup(format!(
                    "--seat {seat}: {} holds no actions of that seat",
                    opts.bag.display()
                )));
            }
            if script.rejected > 0 {
                log::warn!(
                    "{} recorded actions of {seat} were malformed or conflicting and are ignored",
                    script.rejected
                );
            }
            if script.corrected > 0 {
                log::warn!(
                    "{} steps of {seat} take the move the recorded world applied, not the first action on the wire",
                    script.corrected
                );
            }
            play_seat(&script, &exp, opts, args)
        }
        None => {
            // Another tool's bag: its topics pass through without the experiment.
            if let Err(e) = &bag.experiment {
                log::info!("{e}; republishing without it");
            }
            let exp = bag.experiment.as_ref().ok();
            republish(&select(&bag.messages, &opts.topics, &opts.bag)?, exp, opts, args)
        }
    }
}

/// How long a replay waits, once its writers see the readers it was asked to wait for, for those
/// readers to see its writers.
pub const MATCH_SETTLE: Duration = Duration::from_millis(500);

/// A recorded type this package does not know, passed through as bytes.
struct Passed(ros2_client::Publisher<RawCdr>);

impl Republish for Passed {
    fn send(&self, data: &[u8]) -> Result<(), String> {
        let payload = passthrough::payload(data)?;
        self.0.publish(RawCdr(payload.to_vec())).map_err(|e| format!("{e:?}"))
    }
    fn readers(&self, node: &Node) -> usize {
        self.0.get_subscription_count(node).min(rustdds::acknowledging_readers(self.0.guid()))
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
        // Matched on both sides (see super::matched_both_ways).
        self.0.get_subscription_count(node).min(rustdds::acknowledging_readers(self.0.guid()))
    }
}

/// A publisher of `T` on the recorded name with `qos` (from [`replay_qos`]).
fn typed<T: crate::interface::schema::MessageSchema + DeserializeOwned + std::fmt::Debug + 'static>(
    node: &mut Node,
    args: &RosArgs,
    name: &str,
    qos: QosProfile,
) -> Result<Box<dyn Republish>, NodeError> {
    let t = dds_topic::<T>(node, args, name, &qos)?;
    Ok(Box::new(Typed(node.create_publisher::<T>(&t, Some(qos)).map_err(|e| NodeError::Io(e.to_string()))?)))
}

/// What a replay offers on a recorded channel (decision 0027): the reliability and durability
/// its recorded publishers offered, where they agreed (as `ros2 bag play` does; our bags record
/// the registry's QoS); else the registry topic's own QoS for a type of ours and rosbag2's
/// default (reliable, volatile) for one passed through. Always a deep writer history, so a fast
/// replay cannot drop a sample before it is acknowledged. An unreadable profile list is the
/// error.
fn replay_qos(m: &RawMessage, topic: Option<Topic>) -> Result<QosProfile, String> {
    let offer = playback_offer(&m.channel.offered_qos_profiles)?;
    if offer.source == OfferSource::Mixed {
        log::warn!("{}: its recorded publishers offered different QoS; replayed with the default", m.topic());
    }
    let latched = match offer.source {
        OfferSource::Recorded => offer.transient_local,
        OfferSource::NotRecorded | OfferSource::Mixed => topic.is_some_and(|t| t.latched()),
    };
    let qos = if latched { latched_qos() } else { default_qos() };
    let qos = if offer.reliable { qos } else { qos.reliability_best_effort() };
    Ok(qos.history(History::KeepLast { depth: 4096 }))
}

/// The registry's topic for a recorded channel: by its name, or else by its type (a renamed
/// topic); `None` for a type this package does not know.
fn registry_topic(name: &str, type_name: &str, seats: &[Seat]) -> Option<Topic> {
    Topic::from_recorded(name, seats)
        .filter(|t| t.ros_type() == type_name)
        .or_else(|| Topic::all(seats).into_iter().find(|t| t.ros_type() == type_name))
}

fn publisher_for(
    node: &mut Node,
    args: &RosArgs,
    m: &RawMessage,
    seats: &[Seat],
) -> Result<Option<Box<dyn Republish>>, NodeError> {
    let topic = registry_topic(m.topic(), &m.channel.type_name, seats);
    let qos = match replay_qos(m, topic) {
        Ok(qos) => qos,
        Err(why) => {
            log::warn!("{}: not replayed: {why}", m.topic());
            return Ok(None);
        }
    };
    let Some(topic) = topic else {
        return Ok(match passthrough::publisher(node, args, &m.channel, qos)? {
            Ok(p) => {
                log::info!("{}: type {} passed through as recorded", m.topic(), m.channel.type_name);
                Some(Box::new(Passed(p)))
            }
            Err(why) => {
                log::warn!("{}: not replayed: {why}", m.topic());
                None
            }
        });
    };
    with_message_type!(topic, T => typed::<T>(node, args, m.topic(), qos).map(Some))
}

fn republish(
    messages: &[&RawMessage],
    exp: Option<&Experiment>,
    opts: &ReplayOptions,
    args: &RosArgs,
) -> Result<ReplayReport, NodeError> {
    let (_context, mut node) = make_node(args, "bag_replay")?;
    let mut publishers: std::collections::BTreeMap<String, Option<Box<dyn Republish>>> = Default::default();
    for m in messages {
        if !publishers.contains_key(m.topic()) {
            let seats = exp.map_or(&Seat::BOTH[..], Experiment::seats);
            publishers.insert(m.topic().to_string(), publisher_for(&mut node, args, m, seats)?);
        }
    }
    let executor = smol::Executor::new();
    super::spin(&executor, &mut node, args)?;
    smol::block_on(executor.run(async {
        let ready = wait_until(opts.discovery_timeout, || {
            publishers.values().flatten().all(|p| p.readers(&node) >= opts.readers)
        })
        .await;
        if !ready {
            return Err(NodeError::Timeout(format!(
                "fewer than {} readers on some topic after {:?}",
                opts.readers, opts.discovery_timeout
            )));
        }
        // Our writers have seen the readers; the readers may not have seen our writers yet, and
        // a volatile sample sent before that is lost to them (5 of 17 runs at --speed max lost
        // samples). Give discovery the time to finish both ways.
        if opts.readers > 0 {
            smol::Timer::after(MATCH_SETTLE).await;
        }
        log::info!("replaying {} messages on {} topics from {}", messages.len(), publishers.len(), opts.bag.display());
        let report = send_all(messages, &publishers, opts.speed).await;
        super::linger_for_delivery().await;
        Ok(report)
    }))
}

/// Publishes every message at its recorded offset (scaled by `speed`).
async fn send_all(
    messages: &[&RawMessage],
    publishers: &std::collections::BTreeMap<String, Option<Box<dyn Republish>>>,
    speed: Speed,
) -> ReplayReport {
    let mut report = ReplayReport::default();
    let t0 = messages.first().map_or(0, |m| m.log_time);
    let start = Instant::now();
    for m in messages {
        if let Speed::Factor(f) = speed {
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
    report
}

/// The live world's experiment, from its latched `world/parameters`.
fn live_experiment(text: &str) -> Result<Experiment, String> {
    let v: serde_json::Value = serde_json::from_str(text).map_err(|e| e.to_string())?;
    let raw: RawParams = serde_json::from_value(v["config"].clone()).map_err(|e| format!("config: {e}"))?;
    config::validate_file(std::path::Path::new("world/parameters"), &raw).map_err(|e| e.to_string())
}

/// The experiment the live session plays: the world's (from its latched parameters), which
/// must have the recorded maze; the recording's if the world publishes none in time.
async fn live_session(
    params: &Subscription<crate::interface::std_types::StdString>,
    recorded: &Experiment,
    opts: &ReplayOptions,
) -> Result<Experiment, NodeError> {
    let deadline = Instant::now() + opts.discovery_timeout;
    let live = loop {
        if let Ok(Some((p, _))) = params.take() {
            break Some(p.data);
        }
        if Instant::now() > deadline {
            break None;
        }
        smol::Timer::after(Duration::from_millis(10)).await;
    };
    match live.as_deref().map(live_experiment) {
        Some(Ok(exp)) if exp.maze != recorded.maze || exp.horizon() != recorded.horizon() => {
            Err(NodeError::Setup(format!(
                "the live world's maze differs from the one in {}: recorded moves would mean nothing there",
                opts.bag.display()
            )))
        }
        Some(Ok(exp)) => Ok(exp),
        Some(Err(e)) => Err(NodeError::Setup(format!("world/parameters: {e}"))),
        None => {
            log::warn!(
                "no world/parameters within {:?}; playing the bag's {} trials",
                opts.discovery_timeout,
                recorded.runs * recorded.trials
            );
            Ok(recorded.clone())
        }
    }
}

fn play_seat(
    script: &SeatScript,
    recorded: &Experiment,
    opts: &ReplayOptions,
    args: &RosArgs,
) -> Result<ReplayReport, NodeError> {
    let seat = script.seat();
    let (_context, mut node) = make_node(args, &format!("{seat}_replay"))?;
    let io = |e: &dyn std::fmt::Display| NodeError::Io(e.to_string());
    let states = subscription(&mut node, args, topics::STATE)?;
    let outcomes = subscription(&mut node, args, topics::OUTCOME)?;
    let params = subscription(&mut node, args, topics::PARAMETERS)?;
    let actions = publisher(&mut node, args, topics::ACTION)?;
    let executor = smol::Executor::new();
    super::spin(&executor, &mut node, args)?;
    smol::block_on(executor.run(async {
        let matched = wait_until(opts.discovery_timeout, || {
            super::matched_both_ways(&actions, &node, 1) && states.get_publisher_count(&node) >= 1
        })
        .await;
        if !matched {
            return Err(NodeError::Timeout(format!("no world node matched within {:?}", opts.discovery_timeout)));
        }
        let live = live_session(&params, recorded, opts).await?;
        log::info!("playing {} recorded actions of {seat} for {} trials", script.len(), live.runs * live.trials);
        let session = Session::of(&live);
        let mut protocol = SeatProtocol::new((1, live.runs as u32), live.trials as u32);
        let mut report = ReplayReport::default();
        let mut ended = BTreeSet::new();
        let mut rejected = 0usize;
        while !protocol.is_done() {
            let input = match super::next_seat_input(&states, &outcomes, &session).await {
                super::Next::Input(input, from) => (input, from),
                super::Next::Idle if states.get_publisher_count(&node) == 0 => {
                    let total = live.runs * live.trials;
                    return Err(NodeError::Timeout(format!(
                        "the world went away after {} of {total} trials",
                        ended.len()
                    )));
                }
                super::Next::Idle => continue,
                super::Next::Rejected(why) => {
                    rejected += 1;
                    super::log_rejection(rejected, &why);
                    continue;
                }
            };
            let followed = protocol.world().is_none_or(|w| w == input.1);
            if let (SeatInput::End(e), true) = (&input.0, followed) {
                if ended.insert(e.key) {
                    log::info!("{}: {} after {} steps", e.key, e.result.name(), e.steps);
                }
            }
            for turn in protocol.push_from(input.0, input.1) {
                if let SeatTurn::Answer(state) = turn {
                    let (action, recorded) = script.answer(&state);
                    actions.publish(boundary::action(&action, now_stamp())).map_err(|e| io(&format!("{e:?}")))?;
                    let counter = if recorded { &mut report.answered.0 } else { &mut report.answered.1 };
                    *counter += 1;
                }
            }
        }
        report.outcomes = ended.len();
        if protocol.foreign > 0 {
            log::warn!("refused {} world messages from another participant than the world followed", protocol.foreign);
        }
        super::linger_for_delivery().await;
        Ok(report)
    }))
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
