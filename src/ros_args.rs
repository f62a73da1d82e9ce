//! ROS 2 command-line arguments (`--ros-args … [--]`), as `ros2 run` and launch files pass
//! them: `-r/--remap [NODE:]FROM:=TO` (including `__node:=` and `__ns:=`), `-p/--param
//! NAME:=VALUE`, `--params-file FILE`, `--log-level [LOGGER:=]LEVEL`. Anything else inside
//! `--ros-args` is kept in `unsupported` so the node can warn about it (decision 0011).
//! `config::ParamTree` merges the parameter file and the `-p` overrides.
//!
//! Remaps resolve as rcl resolves them: FROM and TO are expanded in the node's namespace
//! (`chatter` → `/ns/chatter`, `~/x` → `/ns/node/x`), the first rule whose expanded FROM equals
//! the expanded topic name wins, and a `NODE:` prefix limits a rule to that node.

use std::path::PathBuf;

/// Parsed ROS arguments plus the program's own arguments.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RosArgs {
    /// Arguments outside `--ros-args` sections.
    pub program_args: Vec<String>,
    /// `__node:=` remap.
    pub node_name: Option<String>,
    /// `__ns:=` remap.
    pub namespace: Option<String>,
    /// Topic or service remaps, in the order given.
    pub remaps: Vec<Remap>,
    /// `-p name:=value`, value as written (YAML).
    pub params: Vec<(String, String)>,
    /// `--params-file` paths, in order.
    pub params_files: Vec<PathBuf>,
    /// `--log-level` values, in the order given.
    pub log_levels: Vec<LogLevel>,
    /// Flags we accept but ignore, or do not know.
    pub unsupported: Vec<String>,
}

/// A remap rule `[node:]from:=to`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Remap {
    /// The node the rule is limited to, if any.
    pub node: Option<String>,
    /// The name to replace (relative, private or absolute).
    pub from: String,
    /// Its replacement.
    pub to: String,
}

/// A `--log-level` argument: the default level, or one logger's (rcl's names).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum LogLevel {
    /// `--log-level LEVEL`.
    Default(log::LevelFilter),
    /// `--log-level LOGGER:=LEVEL`, e.g. `lab.maze_world:=debug`.
    Logger(String, log::LevelFilter),
}

/// rcl's level names (any case); `fatal` is `log`'s error, `unset` keeps the default.
fn level(arg: &str, name: &str) -> Result<Option<log::LevelFilter>, String> {
    match name.to_ascii_lowercase().as_str() {
        "debug" => Ok(Some(log::LevelFilter::Debug)),
        "info" => Ok(Some(log::LevelFilter::Info)),
        "warn" | "warning" => Ok(Some(log::LevelFilter::Warn)),
        "error" | "fatal" => Ok(Some(log::LevelFilter::Error)),
        "unset" => Ok(None),
        _ => Err(format!("--log-level {arg}: {name:?} is not a level (debug, info, warn, error, fatal, unset)")),
    }
}

fn split_assignment(flag: &str, value: &str) -> Result<(String, String), String> {
    value
        .split_once(":=")
        .map(|(a, b)| (a.to_string(), b.to_string()))
        .ok_or_else(|| format!("{flag} {value:?}: expected NAME:=VALUE"))
}

/// Parses a full argument list (without the program name).
pub fn parse<I: IntoIterator<Item = String>>(args: I) -> Result<RosArgs, String> {
    let mut out = RosArgs::default();
    let mut it = args.into_iter();
    let mut in_ros = false;
    while let Some(arg) = it.next() {
        if !in_ros {
            if arg == "--ros-args" {
                in_ros = true;
            } else {
                out.program_args.push(arg);
            }
            continue;
        }
        let mut value = |flag: &str| it.next().ok_or_else(|| format!("{flag} needs a value"));
        match arg.as_str() {
            "--" => in_ros = false,
            "--ros-args" => {}
            "-r" | "--remap" => {
                let given = value(&arg)?;
                let (from, to) = split_assignment(&arg, &given)?;
                let (node, from) = match from.split_once(':') {
                    Some((node, from)) => (Some(node.to_string()), from.to_string()),
                    None => (None, from),
                };
                match (node, from.as_str()) {
                    (None, "__node" | "__name") => out.node_name = Some(to),
                    (None, "__ns") => out.namespace = Some(to),
                    (Some(_), "__node" | "__name" | "__ns") => out.unsupported.push(format!("{arg} {given}")),
                    (node, _) => out.remaps.push(Remap { node, from, to }),
                }
            }
            "-p" | "--param" => out.params.push(split_assignment(&arg, &value(&arg)?)?),
            "--params-file" => out.params_files.push(PathBuf::from(value(&arg)?)),
            "--log-level" => {
                let given = value(&arg)?;
                let parsed = match given.split_once(":=") {
                    Some((logger, l)) => level(&given, l)?.map(|l| LogLevel::Logger(logger.to_string(), l)),
                    None => level(&given, &given)?.map(LogLevel::Default),
                };
                out.log_levels.extend(parsed);
            }
            "-e" | "--enclave" | "--log-config-file" => {
                let v = value(&arg)?;
                out.unsupported.push(format!("{arg} {v}"));
            }
            other => out.unsupported.push(other.to_string()),
        }
    }
    Ok(out)
}

/// `name` expanded for node `node` in namespace `ns` (rcl's expansion): absolute names stay,
/// `~` and `~/x` are the node's own (`/ns/node/x`), others are relative to the namespace.
pub fn expand(name: &str, ns: &str, node: &str) -> String {
    let ns = ns.trim_end_matches('/');
    if name.starts_with('/') {
        name.to_string()
    } else if name == "~" {
        format!("{ns}/{node}")
    } else if let Some(rest) = name.strip_prefix("~/") {
        format!("{ns}/{node}/{rest}")
    } else {
        format!("{ns}/{name}")
    }
}

impl RosArgs {
    /// The fully qualified, remapped name of `topic` for node `node` in namespace `ns`.
    pub fn resolve(&self, topic: &str, ns: &str, node: &str) -> String {
        let full = expand(topic, ns, node);
        self.remaps
            .iter()
            .filter(|r| r.node.as_deref().is_none_or(|n| n == node))
            .find(|r| expand(&r.from, ns, node) == full)
            .map_or(full, |r| expand(&r.to, ns, node))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(s: &str) -> Vec<String> {
        s.split_whitespace().map(str::to_string).collect()
    }

    #[test]
    fn parses_remaps_params_and_files() {
        let a = parse(args(
            "--steps 3 --ros-args -r __node:=white_agent -r __ns:=/lab -r /world/state:=/w2 -p white.alpha:=32.0 --params-file a.yaml --log-level debug --enclave /x -- --tail",
        ))
        .unwrap();
        assert_eq!(a.program_args, ["--steps", "3", "--tail"]);
        assert_eq!(a.node_name.as_deref(), Some("white_agent"));
        assert_eq!(a.namespace.as_deref(), Some("/lab"));
        assert_eq!(a.resolve("/world/state", "/", "n"), "/w2");
        assert_eq!(a.resolve("/other", "/", "n"), "/other");
        assert_eq!(a.params, [("white.alpha".to_string(), "32.0".to_string())]);
        assert_eq!(a.params_files, [PathBuf::from("a.yaml")]);
        assert_eq!(a.log_levels, vec![LogLevel::Default(log::LevelFilter::Debug)]);
        assert_eq!(a.unsupported, ["--enclave /x"]);
        assert!(parse(args("--ros-args -p novalue")).unwrap_err().contains("NAME:=VALUE"));
        assert!(parse(args("--ros-args --params-file")).unwrap_err().contains("needs a value"));
    }

    #[test]
    fn remaps_resolve_relative_private_and_node_limited_names_as_rcl_does() {
        let a = parse(args(
            "--ros-args -r world/state:=sim_state -r ~/diag:=/d -r maze_world:agents/action:=acts -r /x:=/y -r /x:=/z",
        ))
        .unwrap();
        assert_eq!(a.resolve("world/state", "/lab", "maze_world"), "/lab/sim_state");
        assert_eq!(a.resolve("/lab/world/state", "/lab", "maze_world"), "/lab/sim_state");
        assert_eq!(a.resolve("world/state", "/", "maze_world"), "/sim_state");
        assert_eq!(a.resolve("~/diag", "/lab", "white_agent"), "/d");
        assert_eq!(a.resolve("agents/action", "/lab", "maze_world"), "/lab/acts");
        assert_eq!(a.resolve("agents/action", "/lab", "white_agent"), "/lab/agents/action");
        assert_eq!(a.resolve("/x", "/", "n"), "/y", "the first matching rule wins");
    }

    #[test]
    fn log_levels_take_rcl_names_globally_and_per_logger() {
        let a =
            parse(args("--ros-args --log-level WARN --log-level lab.maze_world:=debug --log-level x:=unset")).unwrap();
        assert_eq!(
            a.log_levels,
            vec![
                LogLevel::Default(log::LevelFilter::Warn),
                LogLevel::Logger("lab.maze_world".into(), log::LevelFilter::Debug)
            ]
        );
        let e = parse(args("--ros-args --log-level verbose")).unwrap_err();
        assert!(e.contains("verbose") && e.contains("debug, info"), "{e}");
    }
}
