//! `log` records to the terminal (env_logger) and to `/rosout` (ROS 2 convention). Only this
//! crate's records are forwarded: the middleware's own logs would recurse into the publisher.

use ros2_client::builtin_interfaces::Time;
use ros2_client::log::LogLevel;
use ros2_client::{NodeLoggingHandle, RosoutRaw};
use std::sync::OnceLock;

struct RosoutLogger {
    terminal: env_logger::Logger,
    node: OnceLock<NodeLoggingHandle>,
}

static LOGGER: OnceLock<&'static RosoutLogger> = OnceLock::new();

impl log::Log for RosoutLogger {
    fn enabled(&self, metadata: &log::Metadata<'_>) -> bool {
        self.terminal.enabled(metadata)
    }

    fn log(&self, record: &log::Record<'_>) {
        if !self.terminal.matches(record) {
            return;
        }
        self.terminal.log(record);
        if let Some(node) = self.node.get() {
            if record.target().starts_with(env!("CARGO_CRATE_NAME")) {
                let level = match record.level() {
                    log::Level::Error => LogLevel::Error,
                    log::Level::Warn => LogLevel::Warn,
                    log::Level::Info => LogLevel::Info,
                    log::Level::Debug | log::Level::Trace => LogLevel::Debug,
                };
                node.rosout_raw(
                    Time::now(),
                    level,
                    node.base_name(),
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

/// Installs the logger (`RUST_LOG`, default `default_filter`), once per process.
pub fn init(default_filter: &str) {
    let terminal = env_logger::Builder::from_env(env_logger::Env::default().default_filter_or(default_filter)).build();
    let max = terminal.filter();
    let logger: &'static RosoutLogger = Box::leak(Box::new(RosoutLogger { terminal, node: OnceLock::new() }));
    if log::set_logger(logger).is_ok() {
        log::set_max_level(max);
        let _ = LOGGER.set(logger);
    }
}

/// From now on, records are also published on the node's `/rosout`.
pub fn attach(node: &ros2_client::Node) {
    if let Some(logger) = LOGGER.get() {
        let _ = logger.node.set(node.logging_handle());
    }
}
