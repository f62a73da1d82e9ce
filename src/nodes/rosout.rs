//! `log` records to the terminal (env_logger) and to `/rosout` (ROS 2 convention). Only this
//! crate's records are forwarded: the middleware's own logs would recurse into the publisher.
//!
//! Levels follow rcl (issue 11): `RUST_LOG` sets the terminal's filter, `--log-level LEVEL`
//! sets the node's level, and `--log-level LOGGER:=LEVEL` sets it when LOGGER is the node's
//! logger name (`lab.maze_world` for `/lab/maze_world`, as rcl names it). The node's level
//! applies to the terminal and to `/rosout` alike. Messages that ros2-client logs as errors on
//! a healthy node (a publisher not matched yet; the spinner gone at exit) are demoted to debug.

use log::Log as _;
use ros2_client::builtin_interfaces::Time;
use ros2_client::log::LogLevel;
use ros2_client::{NodeLoggingHandle, RosoutRaw};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::OnceLock;

use crate::ros_args::LogLevel as LevelArg;

struct RosoutLogger {
    terminal: env_logger::Logger,
    node: OnceLock<(NodeLoggingHandle, String)>,
    /// The level of this crate's records (a `log::LevelFilter` as usize).
    own_level: AtomicUsize,
    /// `--log-level LOGGER:=LEVEL` rules, applied when the node's logger name is known.
    per_logger: Vec<(String, log::LevelFilter)>,
}

static LOGGER: OnceLock<&'static RosoutLogger> = OnceLock::new();

const OWN: &str = env!("CARGO_CRATE_NAME");

/// ros2-client's error messages that a healthy node produces: a matched-count query before
/// the first match, and a spinner that ended before the node was dropped.
const BENIGN_ERRORS: [&str; 3] =
    ["get_subscription_count: Publisher", "get_publisher_count: Subscriber", "Cannot notify spin task to stop"];

/// The name of ros2-client's span around a /rosout write.
const ROSOUT_SPAN: &str = "rosout_raw";

fn level_filter(n: usize) -> log::LevelFilter {
    [
        log::LevelFilter::Off,
        log::LevelFilter::Error,
        log::LevelFilter::Warn,
        log::LevelFilter::Info,
        log::LevelFilter::Debug,
        log::LevelFilter::Trace,
    ]
    .get(n)
    .copied()
    .unwrap_or(log::LevelFilter::Trace)
}

impl RosoutLogger {
    fn own(&self, target: &str) -> bool {
        target.starts_with(OWN)
    }

    fn passes(&self, metadata: &log::Metadata<'_>) -> bool {
        if self.own(metadata.target()) {
            metadata.level() <= level_filter(self.own_level.load(Ordering::Relaxed))
        } else {
            self.terminal.enabled(metadata)
        }
    }

    fn benign(record: &log::Record<'_>) -> bool {
        record.level() == log::Level::Error
            && match record.target() {
                "ros2_client::node" => {
                    let text = record.args().to_string();
                    BENIGN_ERRORS.iter().any(|b| text.starts_with(b))
                }
                // ros2-client opens an ERROR-level `tracing` span around each /rosout write;
                // tracing's `log` bridge prints the span itself as an ERROR record.
                "tracing::span" => record.args().to_string().starts_with(ROSOUT_SPAN),
                _ => false,
            }
    }
}

impl log::Log for RosoutLogger {
    fn enabled(&self, metadata: &log::Metadata<'_>) -> bool {
        self.passes(metadata) || metadata.target() == "ros2_client::node"
    }

    fn log(&self, record: &log::Record<'_>) {
        if Self::benign(record) {
            let demoted = log::Record::builder()
                .args(*record.args())
                .level(log::Level::Debug)
                .target(record.target())
                .module_path(record.module_path())
                .file(record.file())
                .line(record.line())
                .build();
            if self.passes(demoted.metadata()) {
                self.terminal.log(&demoted);
            }
            return;
        }
        if !self.passes(record.metadata()) {
            return;
        }
        self.terminal.log(record);
        if let Some((node, logger_name)) = self.node.get() {
            if self.own(record.target()) {
                let level = match record.level() {
                    log::Level::Error => LogLevel::Error,
                    log::Level::Warn => LogLevel::Warn,
                    log::Level::Info => LogLevel::Info,
                    log::Level::Debug | log::Level::Trace => LogLevel::Debug,
                };
                node.rosout_raw(
                    Time::now(),
                    level,
                    logger_name,
                    &record.args().to_string(),
                    record.file().unwrap_or(""),
                    record.module_path().unwrap_or(""),
                    record.line().unwrap_or(0),
                );
            }
        }
    }

    fn flush(&self) {
        self.terminal.flush();
    }
}

/// The level `RUST_LOG` (or `default_filter`) gives this crate's records.
fn own_level_of(filter: &env_logger::Logger) -> log::LevelFilter {
    [log::Level::Trace, log::Level::Debug, log::Level::Info, log::Level::Warn, log::Level::Error]
        .into_iter()
        .find(|&l| filter.enabled(&log::Metadata::builder().target(OWN).level(l).build()))
        .map_or(log::LevelFilter::Off, |l| l.to_level_filter())
}

/// Installs the logger (`RUST_LOG`, default `default_filter`, then the `--log-level`
/// arguments), once per process.
pub fn init(default_filter: &str, levels: &[LevelArg]) {
    let env = || env_logger::Env::default().default_filter_or(default_filter);
    let own_default = own_level_of(&env_logger::Builder::from_env(env()).build());
    // The terminal lets this crate's records through; their level is decided here.
    let terminal = env_logger::Builder::from_env(env()).filter_module(OWN, log::LevelFilter::Trace).build();
    let mut own = own_default;
    let mut per_logger = Vec::new();
    for l in levels {
        match l {
            LevelArg::Default(level) => own = *level,
            LevelArg::Logger(name, level) => per_logger.push((name.clone(), *level)),
        }
    }
    let max = terminal.filter().max(log::LevelFilter::Debug);
    let logger: &'static RosoutLogger = Box::leak(Box::new(RosoutLogger {
        terminal,
        node: OnceLock::new(),
        own_level: AtomicUsize::new(own as usize),
        per_logger,
    }));
    if log::set_logger(logger).is_ok() {
        log::set_max_level(max);
        let _ = LOGGER.set(logger);
    }
}

/// rcl's logger name of a node: its fully qualified name with dots (`/lab/maze_world` →
/// `lab.maze_world`).
pub fn logger_name(fully_qualified: &str) -> String {
    fully_qualified.trim_start_matches('/').replace('/', ".")
}

/// From now on, records are also published on the node's `/rosout`, under its logger name;
/// a `--log-level` rule for that name sets the node's level.
pub fn attach(node: &ros2_client::Node) {
    if let Some(logger) = LOGGER.get() {
        let name = logger_name(&node.fully_qualified_name());
        if let Some((_, level)) = logger.per_logger.iter().rev().find(|(n, _)| *n == name) {
            logger.own_level.store(*level as usize, Ordering::Relaxed);
        }
        let _ = logger.node.set((node.logging_handle(), name));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn logger_names_are_dotted_as_rcl_makes_them() {
        assert_eq!(logger_name("/lab/maze_world"), "lab.maze_world");
        assert_eq!(logger_name("/maze_world"), "maze_world");
    }

    #[test]
    fn the_rosout_span_and_known_messages_are_not_errors_but_other_records_are() {
        let benign = |target: &str, text: &str| {
            RosoutLogger::benign(
                &log::Record::builder().level(log::Level::Error).target(target).args(format_args!("{text}")).build(),
            )
        };
        assert!(benign("tracing::span", "rosout_raw;"));
        assert!(benign("ros2_client::node", "Cannot notify spin task to stop"));
        assert!(!benign("tracing::span", "other_span;"));
        assert!(!benign("ros2_client::node", "rosout_raw;"));
        assert!(!benign(OWN, "rosout_raw;"));
    }

    #[test]
    fn the_own_level_is_read_from_the_filter() {
        let f = env_logger::Builder::new().parse_filters(&format!("warn,{OWN}=debug")).build();
        assert_eq!(own_level_of(&f), log::LevelFilter::Debug);
        let f = env_logger::Builder::new().parse_filters("error").build();
        assert_eq!(own_level_of(&f), log::LevelFilter::Error);
    }
}
