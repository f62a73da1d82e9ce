//! Output files written as a session goes (issue 9): each line is appended, flushed and synced
//! to the storage device when its trial is known, so a process killed at any moment leaves
//! every completed trial on disk. A directory that already holds such a file is never written
//! into.

use std::fs::{File, OpenOptions};
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// One append-only, line-oriented output file.
#[derive(Debug)]
pub struct AppendFile {
    path: PathBuf,
    file: File,
}

impl AppendFile {
    /// Creates `dir/name` with `header`; an existing file is an error naming it.
    pub fn create(dir: &Path, name: &str, header: &str) -> std::io::Result<Self> {
        let path = dir.join(name);
        let file = OpenOptions::new().write(true).create_new(true).open(&path).map_err(|e| {
            let why = if e.kind() == std::io::ErrorKind::AlreadyExists {
                "exists already: a directory holds one run; choose another or move it away".to_string()
            } else {
                e.to_string()
            };
            std::io::Error::new(e.kind(), format!("{}: {why}", path.display()))
        })?;
        let mut me = Self { path, file };
        me.append(header)?;
        Ok(me)
    }

    /// Appends `text` (whole lines) and syncs it to the storage device.
    pub fn append(&mut self, text: &str) -> std::io::Result<()> {
        let at = |e: std::io::Error| std::io::Error::new(e.kind(), format!("{}: {e}", self.path.display()));
        self.file.write_all(text.as_bytes()).map_err(at)?;
        self.file.sync_data().map_err(at)
    }

    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

/// Files `simulate`, `summarize` and `plot` write into a run directory.
const RUN_FILES: [&str; 7] = [
    "trials.csv",
    "steps.jsonl",
    "manifest.json",
    "first_step_values.csv",
    "signalling_sweep.csv",
    "summary.csv",
    "summary.txt",
];

/// Makes `dir` ready for a new run: created if missing; an existing, non-empty one is refused,
/// or with `force` cleared of what a run writes there (its files, `figures/`, a bag directory).
/// Anything else in it is left alone and refuses the run: a tool never deletes what it did not
/// write.
pub fn prepare_run_dir(dir: &Path, force: bool) -> Result<(), String> {
    let err = |e: std::io::Error| format!("{}: {e}", dir.display());
    if !dir.exists() {
        return std::fs::create_dir_all(dir).map_err(err);
    }
    let entries: Vec<std::fs::DirEntry> =
        std::fs::read_dir(dir).map_err(err)?.collect::<Result<_, _>>().map_err(err)?;
    if entries.is_empty() {
        return Ok(());
    }
    if !force {
        return Err(format!(
            "{}: not empty ({} entries): a directory holds one run; choose another, or pass --force to clear the run files in it",
            dir.display(),
            entries.len()
        ));
    }
    let mut removals = Vec::new();
    for e in &entries {
        let path = e.path();
        let name = e.file_name().to_string_lossy().into_owned();
        let removable = if path.is_dir() { run_subdir(&path) } else { RUN_FILES.contains(&name.as_str()) };
        if !removable {
            return Err(format!("{}: --force clears only what a run writes, and {name} is not that", dir.display()));
        }
        removals.push(path);
    }
    for path in removals {
        let done = if path.is_dir() { std::fs::remove_dir_all(&path) } else { std::fs::remove_file(&path) };
        done.map_err(|e| format!("{}: {e}", path.display()))?;
    }
    Ok(())
}

/// A subdirectory a run writes: figures (SVG and PNG only) or a bag (its metadata, MCAP files,
/// repair leftovers and its `analysis/` of CSV files).
fn run_subdir(dir: &Path) -> bool {
    let Ok(entries) = std::fs::read_dir(dir) else { return false };
    let names: Vec<(String, bool)> =
        entries.flatten().map(|e| (e.file_name().to_string_lossy().into_owned(), e.path().is_dir())).collect();
    let all = |ok: &dyn Fn(&str, bool) -> bool| names.iter().all(|(n, d)| ok(n, *d));
    let figures = all(&|n, d| !d && (n.ends_with(".svg") || n.ends_with(".png")));
    let is_bag = names.iter().any(|(n, _)| n == "metadata.yaml");
    let bag = is_bag
        && all(&|n, d| {
            if d {
                n == "analysis" && csv_only(&dir.join(n))
            } else {
                n == "metadata.yaml" || n == ".metadata.yaml.tmp" || n.ends_with(".mcap") || n.ends_with(".broken")
            }
        });
    figures || bag
}

fn csv_only(dir: &Path) -> bool {
    std::fs::read_dir(dir)
        .is_ok_and(|es| es.flatten().all(|e| e.path().is_file() && e.file_name().to_string_lossy().ends_with(".csv")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_are_on_disk_after_each_append_and_an_existing_file_is_never_reused() {
        let dir = std::env::temp_dir().join(format!("ii-append-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let mut f = AppendFile::create(&dir, "t.csv", "a,b\n").unwrap();
        f.append("1,2\n").unwrap();
        assert_eq!(std::fs::read_to_string(dir.join("t.csv")).unwrap(), "a,b\n1,2\n");
        let e = AppendFile::create(&dir, "t.csv", "x\n").unwrap_err().to_string();
        assert!(e.contains("t.csv") && e.contains("exists already"), "{e}");
        assert_eq!(std::fs::read_to_string(dir.join("t.csv")).unwrap(), "a,b\n1,2\n", "untouched");
    }
}
