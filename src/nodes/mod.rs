//! ROS 2 nodes on ros2-client (RustDDS): a maze-world node and one agent node per seat,
//! lock-step over DDS (decision 0010). These modules only wire topics to the library's
//! `World`, `AgentSession` and `AgentRuntime`; the science is in the core.

pub mod agent;
pub mod live_view;
pub mod participant;
pub mod participant_web;
pub mod passthrough;
pub mod prelude;
pub mod recorder;
pub mod replay;
pub mod responses;
pub mod rosout;
pub mod watchdog;
pub mod world;

use crate::error::NodeError;
use crate::interface::boundary::Session;
use crate::interface::schema::MessageSchema;
use crate::interface::topics::{TopicQos, Typed};
use crate::interface::{TrialOutcome, WorldState};
use crate::protocol::{SeatInput, StepState, TrialEnd, WorldSource};
use crate::ros_args::RosArgs;
use ros2_client::qos::{Durability, History, WhenFull};
use ros2_client::{Context, ContextOptions, MessageTypeName, Name, Node, NodeName, NodeOptions, QosProfile};
use ros2_client::{MessageInfo, Subscription};
use std::time::Duration;

/// rclpy's default QoS: reliable, volatile, keep-last 10.
pub fn default_qos() -> QosProfile {
    QosProfile::publisher_default().reliability_reliable(WhenFull::DEFAULT).history(History::KeepLast { depth: 10 })
}

/// For our own readers: the default with a deep history, so a burst (or a flood from a hostile
/// peer) cannot evict a genuine sample before it is taken. Reader history depth takes no part
/// in QoS matching.
pub fn reader_qos() -> QosProfile {
    default_qos().history(History::KeepLast { depth: 4096 })
}

/// Latched: the default plus transient-local durability.
pub fn latched_qos() -> QosProfile {
    default_qos().durability(Durability::TransientLocal)
}

/// `ROS_DOMAIN_ID`, 0 when unset; a bad value is an error naming it.
pub fn domain_id() -> Result<u16, NodeError> {
    match std::env::var("ROS_DOMAIN_ID") {
        Err(_) => Ok(0),
        Ok(v) if v.trim().is_empty() => Ok(0),
        Ok(v) => v
            .trim()
            .parse::<u16>()
            .ok()
            .filter(|d| *d <= 232)
            .ok_or_else(|| NodeError::Setup(format!("ROS_DOMAIN_ID={v:?} is not a domain id (0..232)"))),
    }
}

/// A node of `name` (or its `__node` remap) in the remapped namespace, on `ROS_DOMAIN_ID`.
pub fn make_node(args: &RosArgs, default_name: &str) -> Result<(Context, Node), NodeError> {
    let setup = |e: &dyn std::fmt::Display| NodeError::Setup(e.to_string());
    for flag in &args.unsupported {
        log::warn!("ignoring unsupported ROS argument {flag}");
    }
    let context = Context::with_options(ContextOptions::new().domain_id(domain_id()?)).map_err(|e| setup(&e))?;
    let name = args.node_name.clone().unwrap_or_else(|| default_name.to_string());
    let ns = args.namespace.clone().unwrap_or_else(|| "/".to_string());
    let node_name = NodeName::new(&ns, &name).map_err(|e| setup(&format!("node name {ns}/{name}: {e:?}")))?;
    let node = context.new_node(node_name, NodeOptions::new().enable_rosout(true)).map_err(|e| setup(&e))?;
    rosout::attach(&node);
    Ok((context, node))
}

/// Starts the node's spinner and its watchdog (a dead participant ends the node, status 3)
/// on `executor`.
pub fn spin(executor: &smol::Executor<'_>, node: &mut Node, args: &RosArgs) -> Result<(), NodeError> {
    let name = node.fully_qualified_name().rsplit('/').next().unwrap_or("node").to_string();
    let watchdog = watchdog::Watchdog::new(node, args, &name)?;
    executor.spawn(node.spinner().map_err(|e| NodeError::Io(e.to_string()))?.spin()).detach();
    executor.spawn(watchdog.run()).detach();
    Ok(())
}

/// The DDS topic for message type `T` at `topic` (remapped, relative to the namespace).
pub fn dds_topic<T: MessageSchema>(
    node: &Node,
    args: &RosArgs,
    topic: &str,
    qos: &QosProfile,
) -> Result<rustdds::Topic, NodeError> {
    let type_name = MessageTypeName::new(T::PACKAGE, T::NAME);
    let hash = crate::interface::type_hash::rihs01_of(&T::ros_type(), &T::schema())
        .map_err(|e| NodeError::Setup(format!("the type hash of {}: {e}", T::ros_type())))?;
    announce_type_hash(&type_name, &hash);
    dds_topic_of_type(node, args, topic, type_name, qos)
}

/// [`dds_topic`] for a type known only by its name (a recorded type passed through).
pub fn dds_topic_of_type(
    node: &Node,
    args: &RosArgs,
    topic: &str,
    type_name: MessageTypeName,
    qos: &QosProfile,
) -> Result<rustdds::Topic, NodeError> {
    let fq = node.fully_qualified_name();
    let base = fq.rsplit('/').next().unwrap_or_default();
    let target = args.resolve(topic, node.namespace(), base);
    let name = Name::parse(&target).map_err(|e| NodeError::Setup(format!("topic {target}: {e:?}")))?;
    node.create_topic(&name, type_name, qos).map_err(|e| NodeError::Setup(format!("topic {target}: {e}")))
}

/// The USER_DATA of every endpoint of `type_name` from now on: `typehash=RIHS01_<hex>;`, as rmw
/// puts it from ROS 2 Iron on (REP 2016), so that Iron and later see the hash and can check it.
pub fn announce_type_hash(type_name: &MessageTypeName, hash: &str) {
    rustdds::set_type_user_data(&type_name.dds_msg_type(), user_data_of_hash(hash));
}

/// rmw's USER_DATA text for a type hash.
pub fn user_data_of_hash(hash: &str) -> Vec<u8> {
    format!("typehash={hash};").into_bytes()
}

/// How long a participant stays after its last publication, and how long readers wait for
/// samples that trail the end of a run. A reliable sample lost on the way is repaired only after
/// the writer's next heartbeat (every 100 ms in RustDDS while samples are unacknowledged), and
/// a reader delivers in order, so one lost sample holds back all later ones. A writer that
/// leaves at once can therefore take a whole trial of samples with it.
pub const DELIVERY_GRACE: std::time::Duration = std::time::Duration::from_millis(500);

/// Stays matched for [`DELIVERY_GRACE`], so that lost samples are repaired before the
/// participant goes away.
pub async fn linger_for_delivery() {
    smol::Timer::after(DELIVERY_GRACE).await;
}

/// The QoS a topic is offered with.
pub fn offered_qos(qos: TopicQos) -> QosProfile {
    match qos {
        TopicQos::Default => default_qos(),
        TopicQos::Latched => latched_qos(),
    }
}

/// A publisher on `topic` (remapped, relative to the namespace).
pub fn publisher<T: MessageSchema>(
    node: &mut Node,
    args: &RosArgs,
    topic: Typed<T>,
) -> Result<ros2_client::Publisher<T>, NodeError> {
    let t = dds_topic::<T>(node, args, &topic.topic().name(), &offered_qos(topic.topic().qos()))?;
    node.create_publisher::<T>(&t, None)
        .map_err(|e| NodeError::Io(format!("publisher on {}: {e}", topic.topic().name())))
}

/// `publisher` has at least `readers` readers matched on both sides: our side has discovered
/// them and each has acknowledged the writer (an RTPS ACKNACK, which a reader sends only to a
/// writer it has matched; counted by the vendored RustDDS, PATCHED.md). Until the reader's side
/// has matched, it drops what the writer sends, so the first samples wait for this
/// (decision 0022).
pub fn matched_both_ways<T: serde::Serialize>(
    publisher: &ros2_client::Publisher<T>,
    node: &Node,
    readers: usize,
) -> bool {
    let matched = publisher.get_subscription_count(node) >= readers;
    let acknowledged = rustdds::acknowledging_readers(publisher.guid()) >= readers;
    if matched && !acknowledged {
        // A reader we matched that never acknowledges may have lost our writer's discovery
        // data for good (decision 0022): announce the writer again, at most every 2 s.
        rustdds::reannounce_writer(publisher.guid(), REANNOUNCE_INTERVAL);
    }
    matched && acknowledged
}

/// How long [`matched_both_ways`] waits for a matched reader's acknowledgement before it
/// announces the writer again: two of RustDDS's 1 s heartbeat periods.
const REANNOUNCE_INTERVAL: std::time::Duration = std::time::Duration::from_secs(2);

/// A subscription to `topic` (remapped, relative to the namespace). Our readers of volatile
/// topics keep a deep history ([`reader_qos`]).
pub fn subscription<T: MessageSchema + serde::de::DeserializeOwned + 'static>(
    node: &mut Node,
    args: &RosArgs,
    topic: Typed<T>,
) -> Result<ros2_client::Subscription<T>, NodeError> {
    let qos = topic.topic().qos();
    let reader = match qos {
        TopicQos::Default => reader_qos(),
        TopicQos::Latched => latched_qos(),
    };
    let t = dds_topic::<T>(node, args, &topic.topic().name(), &offered_qos(qos))?;
    node.create_subscription::<T>(&t, Some(reader))
        .map_err(|e| NodeError::Io(format!("subscription to {}: {e}", topic.topic().name())))
}

/// Logs the first rejections, then every 1000th, so that a flood cannot flood the log.
pub fn log_rejection(count: usize, what: &dyn std::fmt::Display) {
    if count <= 10 || count.is_multiple_of(1000) {
        log::warn!("{what} ({count} rejected so far)");
    }
}

/// Waits until `ready` holds, polling every 10 ms; false once `timeout` has passed.
pub async fn wait_until(timeout: std::time::Duration, mut ready: impl FnMut() -> bool) -> bool {
    let deadline = std::time::Instant::now() + timeout;
    while !ready() {
        if std::time::Instant::now() > deadline {
            return false;
        }
        smol::Timer::after(std::time::Duration::from_millis(10)).await;
    }
    true
}

/// What a seat received next.
pub enum Next {
    /// A checked state or outcome, and the participant that sent it.
    Input(SeatInput, WorldSource),
    /// Nothing for a second.
    Idle,
    /// A malformed or unreadable message, and why.
    Rejected(String),
}

/// The next checked state or outcome for a seat (the agent's, a replayed participant's), with
/// the participant that sent it: seats follow one world (decision 0024).
pub async fn next_seat_input(
    states: &Subscription<WorldState>,
    outcomes: &Subscription<TrialOutcome>,
    session: &Session<'_>,
) -> Next {
    enum Got {
        State(WorldState, MessageInfo),
        Outcome(TrialOutcome, MessageInfo),
        Idle,
    }
    let got = smol::future::or(
        smol::future::or(async { states.async_take().await.map(|(m, i)| Got::State(m, i)) }, async {
            outcomes.async_take().await.map(|(m, i)| Got::Outcome(m, i))
        }),
        async {
            smol::Timer::after(Duration::from_secs(1)).await;
            Ok(Got::Idle)
        },
    )
    .await;
    match got {
        Ok(Got::State(m, info)) => match StepState::try_from((&m, session)) {
            Ok(s) => Next::Input(SeatInput::State(s), participant_of(&info)),
            Err(e) => Next::Rejected(format!("world state: {e}")),
        },
        Ok(Got::Outcome(m, info)) => match TrialEnd::try_from((&m, session)) {
            Ok(e) => Next::Input(SeatInput::End(e), participant_of(&info)),
            Err(e) => Next::Rejected(format!("outcome: {e}")),
        },
        Ok(Got::Idle) => Next::Idle,
        Err(e) => Next::Rejected(format!("unreadable message: {e:?}")),
    }
}

/// The DDS participant of a writer: the GUID prefix its writers share.
pub fn participant_of(info: &MessageInfo) -> WorldSource {
    let guid = info.publisher_gid().to_bytes16();
    let mut prefix = [0; 12];
    prefix.copy_from_slice(&guid[..12]);
    WorldSource(prefix)
}

/// Nanoseconds since the Unix epoch, for stamps.
pub fn now_stamp() -> crate::interface::Time {
    let ns = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos() as u64);
    crate::interface::Time::from_nanos(ns)
}

/// True when only the loopback interface is visible (`/proc/self/net/dev` is per network
/// namespace; `/sys/class/net` is not). Every DDS test checks this before creating a participant.
pub fn only_loopback() -> bool {
    std::fs::read_to_string("/proc/self/net/dev")
        .map(|t| t.lines().skip(2).filter_map(|l| l.split(':').next()).map(str::trim).all(|i| i == "lo"))
        .unwrap_or(false)
}

/// The `main` of a node binary: logging (terminal and `/rosout`), ROS arguments, `run`, and
/// exit status 2 with the error on failure.
pub fn node_main(name: &str, run: fn(&RosArgs) -> Result<(), NodeError>) -> std::process::ExitCode {
    let args = crate::ros_args::parse(std::env::args().skip(1));
    // Span records of ros2-client's instrumented calls are noise on the terminal.
    let levels = args.as_ref().map(|a| a.log_levels.as_slice()).unwrap_or_default();
    rosout::init("info,rustdds=error,ros2_client=warn,tracing::span=off", levels);
    match args.map_err(NodeError::Setup).and_then(|a| run(&a)) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{name}: {e}");
            std::process::ExitCode::from(2)
        }
    }
}
