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

/// The profiles as YAML text, for MCAP channel metadata (and Humble's `metadata.yaml`):
/// Jazzy names the policies, Humble (metadata version 5) writes rmw's enum numbers, which
/// Jazzy's reader still recognises.
pub fn offered_yaml(topic: &str, distro: RosDistro) -> String {
    let profiles = offered(topic);
    if profiles.is_empty() {
        return String::new();
    }
    let text = match distro {
        RosDistro::Jazzy => serde_yaml::to_string(&profiles),
        RosDistro::Humble => serde_yaml::to_string(&profiles.iter().map(HumbleProfile::of).collect::<Vec<_>>()),
    };
    text.map(|s| s.trim_end().to_string()).unwrap_or_default()
}

/// The ROS 2 release whose rosbag2 a bag is written for (decision 0023).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RosDistro {
    /// rosbag2 0.15 (Humble): `metadata.yaml` version 5, QoS as YAML text with enum numbers.
    Humble,
    /// rosbag2 0.26 (Jazzy): version 9, structured QoS with names, type hashes.
    #[default]
    Jazzy,
}

impl std::str::FromStr for RosDistro {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "humble" => Ok(Self::Humble),
            "jazzy" => Ok(Self::Jazzy),
            other => Err(format!("ros_distro {other:?}: expected humble or jazzy")),
        }
    }
}

impl RosDistro {
    /// The name rosbag2 writes (`ros_distro`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Humble => "humble",
            Self::Jazzy => "jazzy",
        }
    }
}

/// A profile as Humble's rosbag2 encodes it: rmw's enum values as numbers.
#[derive(Serialize)]
struct HumbleProfile {
    history: u8,
    depth: u32,
    reliability: u8,
    durability: u8,
    deadline: Duration,
    lifespan: Duration,
    liveliness: u8,
    liveliness_lease_duration: Duration,
    avoid_ros_namespace_conventions: bool,
}

impl HumbleProfile {
    /// rmw_qos_*_policy_t: keep_last 1, reliable 1, transient_local 1 / volatile 2, automatic 1.
    fn of(p: &QosProfile) -> Self {
        let number = |name: &str| match name {
            "keep_last" | "reliable" | "transient_local" | "automatic" => 1,
            "keep_all" | "best_effort" | "volatile" => 2,
            "manual_by_topic" => 3,
            _ => 0, // system default
        };
        Self {
            history: number(p.history),
            depth: p.depth,
            reliability: number(p.reliability),
            durability: number(p.durability),
            deadline: p.deadline,
            lifespan: p.lifespan,
            liveliness: number(p.liveliness),
            liveliness_lease_duration: p.liveliness_lease_duration,
            avoid_ros_namespace_conventions: p.avoid_ros_namespace_conventions,
        }
    }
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
        let yaml = offered_yaml("/maze/markers", RosDistro::Jazzy);
        assert!(yaml.starts_with("- history: keep_last\n") && yaml.contains("durability: transient_local"), "{yaml}");
        let humble = offered_yaml("/maze/markers", RosDistro::Humble);
        assert!(humble.starts_with("- history: 1\n") && humble.contains("durability: 1\n"), "{humble}");
        assert!(offered_yaml("/world/state", RosDistro::Humble).contains("durability: 2\n"));
    }
}
