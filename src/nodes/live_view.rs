//! The live view node (issue 10): a Foxglove WebSocket server (the official `foxglove` SDK,
//! protocol `foxglove.websocket.v1`) that publishes every topic of the registry, as CDR with
//! its `ros2msg` schema, so the Foxglove app (`ws://127.0.0.1:8765`, layout in
//! `docs/foxglove/`) shows the maze, the poses, both agents' beliefs and the outcomes live with
//! no ROS installation. It only forwards: each sample taken from DDS is logged on its channel
//! as it came. Latched topics (layout, markers, parameters) are sent again every
//! [`LATCHED_PERIOD`], since the protocol has no latching and a client may connect late. It
//! ends after the session's last outcome (as the recorder does), or on SIGINT or SIGTERM.

use super::{make_node, subscription, wait_until};
use crate::config::{LiveViewParams, NodeConfig};
use crate::error::NodeError;
use crate::interface::schema::MessageSchema;
use crate::interface::std_types::TypeName as _;
use crate::interface::topics::{Topic, Typed};
use crate::ros_args::RosArgs;
use crate::with_message_type;
use async_signal::{Signal, Signals};
use futures::{FutureExt as _, StreamExt as _};
use ros2_client::{Node, Subscription};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// How often the latched topics' last samples are sent again.
pub const LATCHED_PERIOD: Duration = Duration::from_secs(1);

/// One forwarded topic.
trait Forwarding {
    /// Logs every pending sample on the channel; returns how many.
    fn drain(&mut self) -> usize;
    /// Sends the last sample again (latched topics).
    fn repeat(&self);
    /// Matched writers of the topic.
    fn writers(&self, node: &Node) -> usize;
}

struct Forwarded<T> {
    topic: Topic,
    sub: Subscription<T>,
    channel: Arc<foxglove::RawChannel>,
    last: Option<Vec<u8>>,
}

impl<T: MessageSchema + serde::de::DeserializeOwned + 'static> Forwarding for Forwarded<T> {
    fn drain(&mut self) -> usize {
        let mut taken = 0;
        loop {
            match self.sub.take() {
                Ok(Some((m, _))) => match crate::interface::encode(&m) {
                    Ok(bytes) => {
                        self.channel.log(&bytes);
                        if self.topic.latched() {
                            self.last = Some(bytes);
                        }
                        taken += 1;
                    }
                    Err(e) => log::warn!("{}: not forwarded: {e}", self.topic.absolute()),
                },
                Ok(None) => return taken,
                Err(e) => log::warn!("{}: unreadable sample not forwarded: {e:?}", self.topic.absolute()),
            }
        }
    }
    fn repeat(&self) {
        if let Some(bytes) = &self.last {
            self.channel.log(bytes);
        }
    }
    fn writers(&self, node: &Node) -> usize {
        self.sub.get_publisher_count(node)
    }
}

fn forward(
    node: &mut Node,
    args: &RosArgs,
    topic: Topic,
    ctx: &Arc<foxglove::Context>,
) -> Result<Box<dyn Forwarding>, NodeError> {
    with_message_type!(topic, T => {
        let typed: Typed<T> = Typed::assume(topic);
        let schema = foxglove::Schema::new(T::ros_type(), "ros2msg", T::schema().into_bytes());
        let channel = foxglove::ChannelBuilder::new(topic.absolute())
            .message_encoding("cdr")
            .schema(schema)
            .context(ctx)
            .build_raw()
            .map_err(|e| NodeError::Setup(format!("live view channel {}: {e}", topic.absolute())))?;
        let sub = subscription(node, args, typed)?;
        Ok(Box::new(Forwarded { topic, sub, channel, last: None }) as Box<dyn Forwarding>)
    })
}

/// Serves the live view of the experiment in `--params-file` until its last outcome.
pub fn run(args: &RosArgs) -> Result<(), NodeError> {
    let cfg = NodeConfig::<LiveViewParams>::from_ros_args(args)?;
    let (params, exp) = (&cfg.params, &cfg.experiment.experiment);
    let replayed = super::prelude::replayed_trials(params.resume_from.as_deref())?;
    let expected = (exp.runs * exp.trials).saturating_sub(replayed);
    let ctx = foxglove::Context::new();
    let server = foxglove::WebSocketServer::new()
        .name("interactive_inference")
        .bind(params.address.to_string(), params.port)
        .context(&ctx)
        .start_blocking()
        .map_err(|e| NodeError::Setup(format!("live view on {}:{}: {e}", params.address, params.port)))?;
    // On stdout, so that a launcher (or a test) knows the port when it was 0.
    println!("live view: ws://{}:{}", params.address, server.port());
    let (_context, mut node) = make_node(args, "live_view")?;
    let mut topics: Vec<(Topic, Box<dyn Forwarding>)> = Topic::all(exp.seats())
        .into_iter()
        .map(|t| Ok((t, forward(&mut node, args, t, &ctx)?)))
        .collect::<Result<_, NodeError>>()?;
    let mut signals = Signals::new([Signal::Int, Signal::Term]).map_err(|e| NodeError::Io(e.to_string()))?;
    let executor = smol::Executor::new();
    super::spin(&executor, &mut node, args)?;
    let result = smol::block_on(executor.run(async {
        let appeared = wait_until(params.discovery_timeout, || {
            topics.iter().any(|(t, f)| *t == Topic::State && f.writers(&node) >= 1)
        })
        .await;
        if !appeared {
            return Err(NodeError::Timeout(format!("no world publishing within {:?}", params.discovery_timeout)));
        }
        log::info!("live view of {} ({expected} trials)", exp.name);
        forward_session(&mut topics, expected, &mut signals).await;
        Ok(())
    }));
    // Stops the server's tasks; the process ends right after.
    server.stop().detach_all();
    result
}

/// Forwards until `expected` outcomes (and the messages trailing the last), or a signal.
async fn forward_session(topics: &mut [(Topic, Box<dyn Forwarding>)], expected: usize, signals: &mut Signals) {
    let (mut seen, mut repeated) = (0, Instant::now());
    let mut until: Option<Instant> = None;
    loop {
        let signalled = signals.next().now_or_never().flatten().and_then(Result::ok).is_some();
        if signalled || until.is_some_and(|u| Instant::now() > u) {
            return;
        }
        let mut any = false;
        for (topic, f) in topics.iter_mut() {
            let n = f.drain();
            any |= n > 0;
            if *topic == Topic::Outcome {
                seen += n;
            }
        }
        if seen >= expected && until.is_none() {
            until = Some(Instant::now() + 2 * super::DELIVERY_GRACE);
        }
        if repeated.elapsed() >= LATCHED_PERIOD {
            topics.iter().filter(|(t, _)| t.latched()).for_each(|(_, f)| f.repeat());
            repeated = Instant::now();
        }
        if !any {
            smol::Timer::after(Duration::from_millis(2)).await;
        }
    }
}
