//! Notices a dead DDS participant (issue 9, decision 0017). Each node publishes a heartbeat on
//! a hidden topic of its own (`_watchdog/<node>`) and reads it back through the same
//! participant. Heartbeats go out on the wire and come back through the participant's event
//! loop, so when they stop coming back while the node keeps sending them, that loop has died
//! (as RustDDS's did on EINTR before the patch). The node then ends with an error naming the
//! cause, instead of living on silent; a supervisor or the experimenter restarts it, and an
//! agent takes its seat again at the next trial.
//!
//! The judgement counts the watchdog's own ticks, not wall time, so a process stopped and
//! resumed (SIGSTOP, Ctrl-Z) is not mistaken for a dead one.

use super::{dds_topic, TopicQos};
use crate::error::NodeError;
use crate::interface::std_types::StdString;
use crate::ros_args::RosArgs;
use ros2_client::{Node, Publisher, Subscription};
use std::time::Duration;

/// Time between heartbeats.
pub const TICK: Duration = Duration::from_millis(500);

/// Ticks in a row without a heartbeat back before the participant is declared dead (5 s of
/// running time).
pub const DEAD_AFTER_TICKS: u32 = 10;

/// Whether heartbeats come back, tick by tick.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Pulse {
    silent_ticks: u32,
    seen_any: bool,
}

impl Pulse {
    /// One tick: whether any heartbeat came back since the last one. True when the
    /// participant is dead: none came back for [`DEAD_AFTER_TICKS`] ticks after at least one
    /// had (a participant that never heard itself is still discovering itself).
    pub fn tick(&mut self, heard: bool) -> bool {
        if heard {
            self.seen_any = true;
            self.silent_ticks = 0;
        } else if self.seen_any {
            self.silent_ticks += 1;
        }
        self.silent_ticks >= DEAD_AFTER_TICKS
    }
}

/// A node's heartbeat publisher and its reader of the same topic.
pub struct Watchdog {
    name: String,
    out: Publisher<StdString>,
    back: Subscription<StdString>,
}

impl Watchdog {
    /// The watchdog of `node_name`, on `_watchdog/<node_name>` in the node's namespace.
    pub fn new(node: &mut Node, args: &RosArgs, node_name: &str) -> Result<Self, NodeError> {
        let name = format!("_watchdog/{node_name}");
        let qos = super::offered_qos(TopicQos::Default);
        let topic = dds_topic::<StdString>(node, args, &name, &qos)?;
        let out = node.create_publisher(&topic, None).map_err(|e| NodeError::Setup(format!("{name}: {e}")))?;
        let back = node.create_subscription(&topic, None).map_err(|e| NodeError::Setup(format!("{name}: {e}")))?;
        Ok(Self { name, out, back })
    }

    /// Beats until the participant dies, then ends the process with status 3.
    pub async fn run(self) {
        let mut pulse = Pulse::default();
        let mut n = 0u64;
        loop {
            n += 1;
            if let Err(e) = self.out.publish(StdString { data: n.to_string() }) {
                log::warn!("{}: heartbeat not sent: {e:?}", self.name);
            }
            smol::Timer::after(TICK).await;
            let mut heard = false;
            while let Ok(Some(_)) = self.back.take() {
                heard = true;
            }
            if heard && !pulse.seen_any {
                log::info!("{}: heartbeats come back: watching the DDS participant", self.name);
            }
            if pulse.tick(heard) {
                log::error!(
                    "{}: no heartbeat came back for {} s of running time: the DDS participant has stopped working; ending (restart the node)",
                    self.name,
                    (TICK * DEAD_AFTER_TICKS).as_secs()
                );
                std::process::exit(3);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_a_run_of_silent_ticks_after_a_heard_one_is_death() {
        let mut p = Pulse::default();
        for _ in 0..3 * DEAD_AFTER_TICKS {
            assert!(!p.tick(false), "still discovering itself");
        }
        assert!(!p.tick(true));
        for _ in 0..DEAD_AFTER_TICKS - 1 {
            assert!(!p.tick(false));
        }
        assert!(!p.tick(true), "a heartbeat resets the count");
        for _ in 0..DEAD_AFTER_TICKS - 1 {
            assert!(!p.tick(false));
        }
        assert!(p.tick(false));
    }
}
