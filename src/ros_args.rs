//! ROS 2 command-line arguments (`--ros-args … [--]`), as `ros2 run` and launch files pass
//! them: `-r/--remap FROM:=TO` (including `__node:=` and `__ns:=`), `-p/--param NAME:=VALUE`,
//! `--params-file FILE`, `--log-level LEVEL`. Anything else inside `--ros-args` is kept in
//! `unsupported` so the node can warn about it (decision 0011). `config::ParamTree` merges the
//! parameter file and the `-p` overrides.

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
    /// Topic or service remaps `from:=to`.
    pub remaps: Vec<(String, String)>,
    /// `-p name:=value`, value as written (YAML).
    pub params: Vec<(String, String)>,
    /// `--params-file` paths, in order.
    pub params_files: Vec<PathBuf>,
    /// `--log-level` value.
    pub log_level: Option<String>,
    /// Flags we accept but ignore, or do not know.
    pub unsupported: Vec<String>,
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
                let (from, to) = split_assignment(&arg, &value(&arg)?)?;
                match from.as_str() {
                    "__node" | "__name" => out.node_name = Some(to),
                    "__ns" => out.namespace = Some(to),
                    _ => out.remaps.push((from, to)),
                }
            }
            "-p" | "--param" => out.params.push(split_assignment(&arg, &value(&arg)?)?),
            "--params-file" => out.params_files.push(PathBuf::from(value(&arg)?)),
            "--log-level" => out.log_level = Some(value(&arg)?),
            "-e" | "--enclave" | "--log-config-file" => {
                let v = value(&arg)?;
                out.unsupported.push(format!("{arg} {v}"));
            }
            other => out.unsupported.push(other.to_string()),
        }
    }
    Ok(out)
}

impl RosArgs {
    /// The remapped name of `topic` (exact match of the fully qualified or relative name).
    pub fn remap<'a>(&'a self, topic: &'a str) -> &'a str {
        self.remaps.iter().rev().find(|(from, _)| from == topic).map_or(topic, |(_, to)| to.as_str())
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
        assert_eq!(a.remap("/world/state"), "/w2");
        assert_eq!(a.remap("/other"), "/other");
        assert_eq!(a.params, [("white.alpha".to_string(), "32.0".to_string())]);
        assert_eq!(a.params_files, [PathBuf::from("a.yaml")]);
        assert_eq!(a.log_level.as_deref(), Some("debug"));
        assert_eq!(a.unsupported, ["--enclave /x"]);
        assert!(parse(args("--ros-args -p novalue")).unwrap_err().contains("NAME:=VALUE"));
        assert!(parse(args("--ros-args --params-file")).unwrap_err().contains("needs a value"));
    }
}
