use interactive_inference::maze::Seat;
use interactive_inference::nodes::replay::{self, ReplayOptions, Speed};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Bag directory (metadata.yaml + .mcap).
    bag: PathBuf,
    /// Pace: recorded intervals divided by this factor, or `max` for no waiting.
    #[arg(long, default_value = "1", conflicts_with = "seat")]
    speed: Speed,
    /// Republish only these topics (space- or comma-separated; default: all).
    #[arg(long, num_args = 1.., value_delimiter = ',', conflicts_with = "seat")]
    topics: Vec<String>,
    /// Instead of republishing, play this seat's recorded actions (white or grey) into a
    /// live world, as that participant.
    #[arg(long, value_parser = super::parse_seat)]
    seat: Option<Seat>,
    /// Start only once every replayed topic has this many matched readers.
    #[arg(long, default_value_t = 0, conflicts_with = "seat")]
    readers: usize,
    /// Seconds to wait for those readers, or for the live world.
    #[arg(long, default_value_t = 30.0)]
    discovery_timeout: f64,
    /// ROS arguments (`--ros-args -r …`), for remapping and namespaces.
    #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
    ros_args: Vec<String>,
}

pub fn run(a: Args) -> anyhow::Result<ExitCode> {
    if !(a.discovery_timeout.is_finite() && a.discovery_timeout > 0.0) {
        anyhow::bail!("--discovery-timeout {}: expected a positive number of seconds", a.discovery_timeout);
    }
    let ros = interactive_inference::ros_args::parse(a.ros_args).map_err(anyhow::Error::msg)?;
    let opts = ReplayOptions {
        bag: a.bag,
        speed: a.speed,
        topics: a.topics,
        seat: a.seat,
        readers: a.readers,
        discovery_timeout: Duration::from_secs_f64(a.discovery_timeout),
    };
    let r = replay::run(&opts, &ros)?;
    match opts.seat {
        Some(seat) => outln!(
            "{}: played {} recorded actions and {} waits over {} trials",
            seat.name(),
            r.answered.0,
            r.answered.1,
            r.outcomes
        )?,
        None => outln!("published {} messages ({} skipped)", r.published, r.skipped)?,
    }
    Ok(ExitCode::SUCCESS)
}
