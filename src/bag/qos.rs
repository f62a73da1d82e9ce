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

/// What a replay offers on a passed-through topic, from the profiles its publishers offered
/// when it was recorded: as `ros2 bag play` adapts its offer, the recorded reliability and
/// durability when every recorded profile agrees on them, else rosbag2's default (reliable,
/// volatile). History is the replay's own (deep, so a fast replay drops nothing); deadline,
/// lifespan and liveliness are not offered (they do not decide whether samples arrive).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PlaybackOffer {
    /// Reliable (else best effort).
    pub reliable: bool,
    /// Transient-local (else volatile).
    pub transient_local: bool,
    /// How the offer was found.
    pub source: OfferSource,
}

/// Where a [`PlaybackOffer`] comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OfferSource {
    /// Every recorded profile agreed.
    Recorded,
    /// No profile was recorded: rosbag2's default.
    NotRecorded,
    /// The recorded profiles disagree: rosbag2's default.
    Mixed,
}

impl PlaybackOffer {
    const DEFAULT: Self = Self { reliable: true, transient_local: false, source: OfferSource::NotRecorded };
}

/// The offer for a topic recorded with `offered_qos_profiles` (YAML text, Jazzy's policy names
/// or Humble's rmw enum numbers); an error names the profile and value it cannot read.
pub fn playback_offer(offered_qos_profiles: &str) -> Result<PlaybackOffer, String> {
    if offered_qos_profiles.trim().is_empty() {
        return Ok(PlaybackOffer::DEFAULT);
    }
    let profiles: Vec<serde_yaml::Value> = serde_yaml::from_str(offered_qos_profiles)
        .map_err(|e| format!("offered_qos_profiles is not a YAML list of profiles: {e}"))?;
    let mut offers = Vec::with_capacity(profiles.len());
    for (i, p) in profiles.iter().enumerate() {
        let policy = |key: &str, names: [&str; 2]| -> Result<Option<bool>, String> {
            match p.get(key) {
                // rmw's numbers: 1 is the first name (reliable, transient_local), 2 the second.
                Some(serde_yaml::Value::Number(n)) => match n.as_u64() {
                    Some(1) => Ok(Some(true)),
                    Some(2) => Ok(Some(false)),
                    Some(0 | 3) => Ok(None),
                    _ => Err(format!("profile {} of offered_qos_profiles: {key} {n} is not an rmw {key} value", i + 1)),
                },
                Some(serde_yaml::Value::String(v)) if v == names[0] => Ok(Some(true)),
                Some(serde_yaml::Value::String(v)) if v == names[1] => Ok(Some(false)),
                Some(serde_yaml::Value::String(v)) if v == "system_default" || v == "unknown" => Ok(None),
                None => Ok(None),
                Some(other) => Err(format!(
                    "profile {} of offered_qos_profiles: {key} {other:?}: expected {} or {}",
                    i + 1,
                    names[0],
                    names[1]
                )),
            }
        };
        let reliable = policy("reliability", ["reliable", "best_effort"])?;
        let transient_local = policy("durability", ["transient_local", "volatile"])?;
        // The system default of either is rosbag2's default.
        offers.push((reliable.unwrap_or(true), transient_local.unwrap_or(false)));
    }
    Ok(match offers.split_first() {
        None => PlaybackOffer::DEFAULT,
        Some((first, rest)) if rest.iter().all(|o| o == first) => {
            PlaybackOffer { reliable: first.0, transient_local: first.1, source: OfferSource::Recorded }
        }
        Some(_) => PlaybackOffer { source: OfferSource::Mixed, ..PlaybackOffer::DEFAULT },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_replay_offers_what_every_recorded_publisher_offered_else_rosbag2s_default() {
        let recorded =
            |reliable, transient_local| PlaybackOffer { reliable, transient_local, source: OfferSource::Recorded };
        // Ours, as written for Jazzy and for Humble.
        for distro in [RosDistro::Jazzy, RosDistro::Humble] {
            assert_eq!(playback_offer(&offered_yaml("/maze/layout", distro)), Ok(recorded(true, true)), "{distro:?}");
            assert_eq!(playback_offer(&offered_yaml("/world/state", distro)), Ok(recorded(true, false)), "{distro:?}");
        }
        let jazzy = "- history: keep_last\n  depth: 5\n  reliability: best_effort\n  durability: volatile\n";
        assert_eq!(playback_offer(jazzy), Ok(recorded(false, false)));
        let two_same = "- {reliability: 1, durability: 1}\n- {reliability: 1, durability: 1, depth: 3}\n";
        assert_eq!(playback_offer(two_same), Ok(recorded(true, true)));
        // Publishers that disagreed, none recorded, system defaults: reliable and volatile.
        let mixed =
            "- {reliability: reliable, durability: transient_local}\n- {reliability: reliable, durability: volatile}\n";
        assert_eq!(
            playback_offer(mixed).map(|o| (o.reliable, o.transient_local, o.source)),
            Ok((true, false, OfferSource::Mixed))
        );
        assert_eq!(playback_offer(""), Ok(PlaybackOffer::DEFAULT));
        assert_eq!(playback_offer("[]"), Ok(PlaybackOffer::DEFAULT));
        assert_eq!(playback_offer("- {reliability: 0, durability: system_default}"), Ok(recorded(true, false)));
        // Bad text names what it cannot read.
        let e = playback_offer("- {reliability: sometimes}").unwrap_err();
        assert!(e.contains("profile 1") && e.contains("reliability") && e.contains("sometimes"), "{e}");
        assert!(playback_offer("- {durability: 7}").unwrap_err().contains("durability 7"));
        assert!(playback_offer("reliability: reliable").unwrap_err().contains("not a YAML list"));
    }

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
