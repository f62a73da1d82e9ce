//! The parameter tree of one node section: the parameter file's `ros__parameters` with the
//! command line's overrides merged in by dotted name, each value remembering where it came
//! from. Typed parameters (the experiment's, a node's own) are parsed from it once, and every
//! error names the parameter, its value and its source.

use crate::error::ConfigError;
use serde_yaml::{Mapping, Value};
use std::fmt;
use std::path::{Path, PathBuf};

/// Where a parameter's value came from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ParamSource {
    /// A parameter file.
    File(PathBuf),
    /// A command-line argument, as given (`-p white.alpha:=32.0`, `--trials 5`).
    CommandLine(String),
}

impl fmt::Display for ParamSource {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParamSource::File(path) => write!(f, "{}", path.display()),
            ParamSource::CommandLine(arg) => write!(f, "command line `{arg}`"),
        }
    }
}

/// A parameter file's single node section, with overrides.
#[derive(Debug, Clone)]
pub struct ParamTree {
    file: PathBuf,
    node: String,
    params: Mapping,
    /// Dotted names set from the command line, with the argument as given; later ones win.
    overrides: Vec<(String, String)>,
}

impl ParamTree {
    /// Reads and parses `file` (at most [`MAX_FILE_BYTES`]).
    pub fn load(file: &Path) -> Result<Self, ConfigError> {
        let text = read_limited(file, MAX_FILE_BYTES)?;
        Self::parse(file, &text)
    }

    /// Parses parameter-file text (`file` only names it in errors): exactly one node section
    /// (e.g. `/**:`) holding `ros__parameters`.
    pub fn parse(file: &Path, text: &str) -> Result<Self, ConfigError> {
        let origin = ParamSource::File(file.to_path_buf());
        let parse_err = |message: String| ConfigError::Parse { origin: origin.clone(), message };
        if let Some(line) = too_deep(text) {
            return Err(parse_err(format!("line {line}: nested deeper than {MAX_DEPTH} levels")));
        }
        let doc: Value = serde_yaml::from_str(text).map_err(|e| parse_err(e.to_string()))?;
        let Value::Mapping(sections) = doc else {
            return Err(parse_err(
                "expected a mapping of node sections (e.g. `/**:`) holding `ros__parameters`".into(),
            ));
        };
        if sections.len() != 1 {
            let keys: Vec<String> = sections.keys().map(key_text).collect();
            return Err(parse_err(format!(
                "expected exactly one node section (e.g. `/**:`) holding `ros__parameters`, found {keys:?}"
            )));
        }
        let Some((node, section)) = sections.into_iter().next() else {
            return Err(parse_err("empty file".into()));
        };
        let node = key_text(&node);
        let Value::Mapping(mut section) = section else {
            return Err(parse_err(format!("`{node}` must hold `ros__parameters`")));
        };
        let params = match section.remove("ros__parameters") {
            Some(Value::Mapping(params)) => params,
            Some(_) => return Err(parse_err(format!("`{node}.ros__parameters` must be a mapping of parameters"))),
            None => return Err(parse_err(format!("`{node}` has no `ros__parameters`"))),
        };
        if let Some(other) = section.keys().next() {
            return Err(parse_err(format!("`{node}` holds `{}` besides `ros__parameters`", key_text(other))));
        }
        Ok(Self { file: file.to_path_buf(), node, params, overrides: Vec::new() })
    }

    /// The parameter file.
    pub fn file(&self) -> &Path {
        &self.file
    }

    /// The node key of the section (e.g. `/**`).
    pub fn node(&self) -> &str {
        &self.node
    }

    /// Sets dotted `name` to the YAML `value`; `given_as` is the argument as the user wrote it.
    pub fn set(&mut self, name: &str, value: &str, given_as: String) -> Result<(), ConfigError> {
        let origin = ParamSource::CommandLine(given_as.clone());
        let err = |message: String| ConfigError::Parse { origin: origin.clone(), message };
        let parsed: Value = serde_yaml::from_str(value).map_err(|e| err(format!("the value is not YAML: {e}")))?;
        let parts: Vec<&str> = name.split('.').collect();
        if parts.iter().any(|p| p.is_empty()) {
            return Err(err(format!("`{name}` is not a parameter name")));
        }
        let mut node = &mut self.params;
        for (i, part) in parts.iter().enumerate() {
            let key = Value::String((*part).to_string());
            if i + 1 == parts.len() {
                node.insert(key, parsed);
                break;
            }
            let entry = node.entry(key).or_insert_with(|| Value::Mapping(Mapping::new()));
            node = entry
                .as_mapping_mut()
                .ok_or_else(|| err(format!("`{}` is not a group of parameters", parts[..=i].join("."))))?;
        }
        self.overrides.push((name.to_string(), given_as));
        Ok(())
    }

    /// Removes dotted `name` (and, if that empties them, the groups above it); whether it was
    /// there.
    pub fn remove(&mut self, name: &str) -> bool {
        fn remove_in(map: &mut Mapping, parts: &[&str]) -> bool {
            let Some((first, rest)) = parts.split_first() else { return false };
            let key = Value::String((*first).to_string());
            if rest.is_empty() {
                return map.remove(&key).is_some();
            }
            let Some(Value::Mapping(inner)) = map.get_mut(&key) else { return false };
            let removed = remove_in(inner, rest);
            if removed && inner.is_empty() {
                map.remove(&key);
            }
            removed
        }
        remove_in(&mut self.params, &name.split('.').collect::<Vec<_>>())
    }

    /// Removes the top-level parameter `name` (a node's own parameter) and returns its value
    /// and source.
    pub fn take(&mut self, name: &str) -> Option<(Value, ParamSource)> {
        let value = self.params.remove(name)?;
        Some((value, self.source_of(name)))
    }

    /// Where the value of dotted `key` came from: the last override that set it or a group
    /// holding it, else the file.
    pub fn source_of(&self, key: &str) -> ParamSource {
        let covers = |set: &str| key == set || key.strip_prefix(set).is_some_and(|rest| rest.starts_with('.'));
        match self.overrides.iter().rev().find(|(set, _)| covers(set)) {
            Some((_, given)) => ParamSource::CommandLine(given.clone()),
            None => ParamSource::File(self.file.clone()),
        }
    }

    /// Deserialises the remaining parameters as `T`; an error names the dotted key and its
    /// source.
    pub fn deserialize<T: serde::de::DeserializeOwned>(&self) -> Result<T, ConfigError> {
        serde_path_to_error::deserialize(Value::Mapping(self.params.clone())).map_err(|e| {
            let path = e.path().to_string();
            let inner = e.into_inner().to_string();
            // An unknown field is reported at its parent: name the field itself.
            let unknown = inner.strip_prefix("unknown field `").and_then(|r| r.split('`').next()).map(str::to_string);
            let key = match (unknown, path.as_str()) {
                (Some(field), ".") => field,
                // Some paths already end in the unknown field itself.
                (Some(field), p) if p == field || p.ends_with(&format!(".{field}")) => p.to_string(),
                (Some(field), parent) => format!("{parent}.{field}"),
                (None, _) => path,
            };
            ConfigError::Parse { origin: self.source_of(&key), message: format!("`{key}`: {inner}") }
        })
    }
}

/// Largest parameter file read: the shipped ones are about 2 KB.
pub const MAX_FILE_BYTES: u64 = 1 << 20;

/// Deepest nesting of a parameter file (ours has 3 levels below `ros__parameters`).
pub const MAX_DEPTH: usize = 32;

/// A file's text, refusing anything longer than `limit` bytes (`/dev/zero` included).
pub(crate) fn read_limited(file: &Path, limit: u64) -> Result<String, ConfigError> {
    use std::io::Read as _;
    let read = |source| ConfigError::Read { file: file.to_path_buf(), source };
    let mut text = String::new();
    std::fs::File::open(file).and_then(|f| f.take(limit + 1).read_to_string(&mut text)).map_err(read)?;
    if text.len() as u64 > limit {
        let too_big = std::io::Error::new(std::io::ErrorKind::InvalidData, format!("longer than {limit} bytes"));
        return Err(read(too_big));
    }
    Ok(text)
}

/// The first line where flow brackets or indentation nest deeper than [`MAX_DEPTH`]: the YAML
/// parser would take minutes on a deeply nested file.
fn too_deep(text: &str) -> Option<usize> {
    let mut flow = 0usize;
    for (i, line) in text.lines().enumerate() {
        let indent = line.len() - line.trim_start_matches(' ').len();
        let mut quoted = None;
        for c in line.chars() {
            match (quoted, c) {
                (None, '"' | '\'') => quoted = Some(c),
                (Some(q), c) if c == q => quoted = None,
                (None, '#') => break,
                (None, '[' | '{') => flow += 1,
                (None, ']' | '}') => flow = flow.saturating_sub(1),
                _ => {}
            }
            if flow > MAX_DEPTH {
                return Some(i + 1);
            }
        }
        if indent / 2 > MAX_DEPTH {
            return Some(i + 1);
        }
    }
    None
}

fn key_text(k: &Value) -> String {
    match k {
        Value::String(s) => s.clone(),
        other => serde_yaml::to_string(other).map(|s| s.trim().to_string()).unwrap_or_default(),
    }
}
