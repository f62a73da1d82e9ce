//! The one registry of the session's topics: name (relative to the node namespace), message
//! type, QoS and whether it is latched. The nodes, the recorder, replay, the offline bag writer
//! and the bag reader all take their topics from here, so a new topic is added in one place
//! (plus its message type).

use super::schema::MessageSchema;
use super::std_types::{MarkerArray, PoseStamped, StdString, TypeName};
use super::{AgentAction, AgentDiagnostics, MazeLayout, TrialOutcome, WorldState};
use crate::maze::Seat;
use std::collections::BTreeMap;
use std::marker::PhantomData;

/// A topic of the session.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Topic {
    /// `maze/layout` (`MazeLayout`, latched).
    Layout,
    /// `maze/markers` (`visualization_msgs/MarkerArray`, latched) for RViz and Foxglove.
    Markers,
    /// `world/parameters` (`std_msgs/String`, latched): the run's config, seed and RNG as JSON.
    Parameters,
    /// `world/state` (`WorldState`), one per step.
    State,
    /// `agents/action` (`AgentAction`) of every seat.
    Action,
    /// `agents/<seat>/diagnostics` (`AgentDiagnostics`).
    Diagnostics(Seat),
    /// `agents/<seat>/pose` (`geometry_msgs/PoseStamped`) for RViz and Foxglove.
    Pose(Seat),
    /// `world/outcome` (`TrialOutcome`), one per trial.
    Outcome,
}

/// How a topic is offered and read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TopicQos {
    /// rclpy's default: reliable, volatile, keep-last 10.
    Default,
    /// The default with transient-local durability: late joiners get the last sample.
    Latched,
}

impl Topic {
    /// Every topic of a session with `seats`, in a fixed order (latched ones first).
    pub fn all(seats: &[Seat]) -> Vec<Topic> {
        let mut all = vec![Topic::Layout, Topic::Markers, Topic::Parameters, Topic::State, Topic::Action];
        all.extend(seats.iter().map(|&s| Topic::Diagnostics(s)));
        all.extend(seats.iter().map(|&s| Topic::Pose(s)));
        all.push(Topic::Outcome);
        all
    }

    /// The name relative to the node namespace, e.g. `world/state`.
    pub fn name(self) -> String {
        match self {
            Topic::Layout => "maze/layout".into(),
            Topic::Markers => "maze/markers".into(),
            Topic::Parameters => "world/parameters".into(),
            Topic::State => "world/state".into(),
            Topic::Action => "agents/action".into(),
            Topic::Diagnostics(s) => format!("agents/{s}/diagnostics"),
            Topic::Pose(s) => format!("agents/{s}/pose"),
            Topic::Outcome => "world/outcome".into(),
        }
    }

    /// The name in the root namespace, as bags of un-namespaced sessions record it.
    pub fn absolute(self) -> String {
        format!("/{}", self.name())
    }

    /// The topic a recorded name stands for: the name itself, or the name in any namespace
    /// (`/lab/world/state`).
    pub fn from_recorded(recorded: &str, seats: &[Seat]) -> Option<Topic> {
        Topic::all(seats).into_iter().find(|t| {
            let name = t.name();
            recorded.strip_suffix(name.as_str()).is_some_and(|ns| ns.is_empty() || ns.ends_with('/'))
        })
    }

    /// The QoS it is offered with.
    pub fn qos(self) -> TopicQos {
        match self {
            Topic::Layout | Topic::Markers | Topic::Parameters => TopicQos::Latched,
            _ => TopicQos::Default,
        }
    }

    /// Latched (transient local).
    pub fn latched(self) -> bool {
        self.qos() == TopicQos::Latched
    }

    /// The ROS type of its messages, e.g. `interactive_inference_msgs/msg/WorldState`.
    pub fn ros_type(self) -> String {
        with_message_type!(self, T => T::ros_type())
    }

    /// The `ros2msg` schema of its messages (for MCAP files).
    pub fn schema(self) -> String {
        with_message_type!(self, T => <T as MessageSchema>::schema())
    }
}

/// [`Topic::from_recorded`] for many messages: each recorded name is looked up once.
#[derive(Debug, Clone)]
pub struct TopicIndex {
    seats: Vec<Seat>,
    known: BTreeMap<String, Option<Topic>>,
}

impl TopicIndex {
    /// An index for a session with `seats`.
    pub fn new(seats: &[Seat]) -> Self {
        Self { seats: seats.to_vec(), known: BTreeMap::new() }
    }

    /// The topic `recorded` stands for.
    pub fn get(&mut self, recorded: &str) -> Option<Topic> {
        if let Some(&t) = self.known.get(recorded) {
            return t;
        }
        let t = Topic::from_recorded(recorded, &self.seats);
        self.known.insert(recorded.to_string(), t);
        t
    }
}

/// Evaluates `$body` with `$T` the message type of `$topic` (for code that must be generic over
/// the message type: typed publishers and subscriptions, decoding).
#[macro_export]
macro_rules! with_message_type {
    ($topic:expr, $T:ident => $body:expr) => {{
        use $crate::interface::topics::Topic as __Topic;
        match $topic {
            __Topic::Layout => {
                type $T = $crate::interface::MazeLayout;
                $body
            }
            __Topic::Markers => {
                type $T = $crate::interface::std_types::MarkerArray;
                $body
            }
            __Topic::Parameters => {
                type $T = $crate::interface::std_types::StdString;
                $body
            }
            __Topic::State => {
                type $T = $crate::interface::WorldState;
                $body
            }
            __Topic::Action => {
                type $T = $crate::interface::AgentAction;
                $body
            }
            __Topic::Diagnostics(_) => {
                type $T = $crate::interface::AgentDiagnostics;
                $body
            }
            __Topic::Pose(_) => {
                type $T = $crate::interface::std_types::PoseStamped;
                $body
            }
            __Topic::Outcome => {
                type $T = $crate::interface::TrialOutcome;
                $body
            }
        }
    }};
}
pub use with_message_type;

/// A topic with the type of its messages, so a publisher or subscription cannot be created
/// with the wrong one.
#[derive(Debug)]
pub struct Typed<T> {
    topic: Topic,
    _message: PhantomData<fn() -> T>,
}

impl<T> Clone for Typed<T> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<T> Copy for Typed<T> {}

impl<T> Typed<T> {
    const fn new(topic: Topic) -> Self {
        Self { topic, _message: PhantomData }
    }

    /// `topic` with message type `T`, for code generic over the registry: the caller
    /// guarantees that `T` is the topic's type, as [`with_message_type!`] does.
    pub(crate) const fn assume(topic: Topic) -> Self {
        Self::new(topic)
    }

    /// The topic.
    pub fn topic(self) -> Topic {
        self.topic
    }
}

/// `maze/layout`.
pub const LAYOUT: Typed<MazeLayout> = Typed::new(Topic::Layout);
/// `maze/markers`.
pub const MARKERS: Typed<MarkerArray> = Typed::new(Topic::Markers);
/// `world/parameters`.
pub const PARAMETERS: Typed<StdString> = Typed::new(Topic::Parameters);
/// `world/state`.
pub const STATE: Typed<WorldState> = Typed::new(Topic::State);
/// `agents/action`.
pub const ACTION: Typed<AgentAction> = Typed::new(Topic::Action);
/// `world/outcome`.
pub const OUTCOME: Typed<TrialOutcome> = Typed::new(Topic::Outcome);

/// `agents/<seat>/diagnostics`.
pub const fn diagnostics(seat: Seat) -> Typed<AgentDiagnostics> {
    Typed::new(Topic::Diagnostics(seat))
}

/// `agents/<seat>/pose`.
pub const fn pose(seat: Seat) -> Typed<PoseStamped> {
    Typed::new(Topic::Pose(seat))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_topic_is_found_again_from_its_recorded_name_in_any_namespace() {
        let seats = Seat::BOTH;
        for t in Topic::all(&seats) {
            assert_eq!(Topic::from_recorded(&t.absolute(), &seats), Some(t));
            assert_eq!(Topic::from_recorded(&format!("/lab{}", t.absolute()), &seats), Some(t));
        }
        assert_eq!(Topic::from_recorded("/my_world/state", &seats), None, "a prefix is not a namespace");
        assert_eq!(Topic::from_recorded("/agents/blue/pose", &seats), None);
        assert_eq!(Topic::all(&seats).len(), 10);
        assert_eq!(Topic::State.ros_type(), "interactive_inference_msgs/msg/WorldState");
        assert_eq!(Topic::Pose(Seat::Grey).ros_type(), "geometry_msgs/msg/PoseStamped");
        assert!(Topic::Markers.latched() && !Topic::Outcome.latched());
    }
}
