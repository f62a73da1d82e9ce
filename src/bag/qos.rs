//! The QoS a topic's publishers offer, as rosbag2 records it (issue 11): in `metadata.yaml`
//! (version 9, Jazzy's structured list) and in each MCAP channel's `offered_qos_profiles`
//! (the same list as YAML text), so that `ros2 bag play` offers latched topics as
//! transient-local again. The values are the registry's (`interface::topics`): reliable,
//! keep-last 10, transient-local for latched topics, volatile otherwise, and rmw's defaults for
//! the rest (infinite deadline, lifespan and lease; automatic liveliness).

use crate::interface::topics::{Topic, TopicQos};
use crate::maze::Seat;
use serde::Serialize;

/// rmw's infinite duration (`RMW_DURATION_INFINITE`), as rosbag2 writes it.
const INFINITE: Duration = Duration { sec: 9_223_372_036, nsec: 854_775_807 };

/// A duration in a QoS profile.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Duration {
    sec: u64,
    nsec: u64,
}

/// One offered QoS profile, with rosbag2's keys and names.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct QosProfile {
    history: &'static str,
    depth: u32,
    reliability: &'static str,
    durability: &'static str,
    deadline: Duration,
    lifespan: Duration,
    liveliness: &'static str,
    liveliness_lease_duration: Duration,
    avoid_ros_namespace_conventions: bool,
}

/// The profiles offered on `topic` (a recorded name, namespaced or not): one, the registry's;
/// none for a topic outside the registry.
pub fn offered(topic: &str) -> Vec<QosProfile> {
    let Some(t) = Topic::from_recorded(topic, &Seat::BOTH) else { return Vec::new() };
    let durability = match t.qos() {
        TopicQos::Latched => "transient_local",
        TopicQos::Default => "volatile",
    };
    vec![QosProfile {
        history: "keep_last",
        depth: 10,
        reliability: "reliable",
        durability,
        deadline: INFINITE,
        lifespan: INFINITE,
        liveliness: "automatic",
        liveliness_lease_duration: INFINITE,
        avoid_ros_namespace_conventions: false,
    }]
}

/// The profiles as YAML text, for MCAP channel metadata.
pub fn offered_yaml(topic: &str) -> String {
    let profiles = offered(topic);
    if profiles.is_empty() {
        return String::new();
    }
    serde_yaml::to_string(&profiles).map(|s| s.trim_end().to_string()).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn latched_topics_are_offered_transient_local() {
        assert_eq!(offered("/maze/layout")[0].durability, "transient_local");
        assert_eq!(offered("/lab/world/parameters")[0].durability, "transient_local");
        assert_eq!(offered("/world/state")[0].durability, "volatile");
        assert!(offered("/chatter").is_empty());
        let yaml = offered_yaml("/maze/markers");
        assert!(yaml.starts_with("- history: keep_last\n") && yaml.contains("durability: transient_local"), "{yaml}");
    }
}
