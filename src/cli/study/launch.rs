//! The nodes of one block attempt: recorder, live view, world, agent and participant node as child
//! processes with the block's parameters, their logs in the attempt's folder, watched until
//! all have ended. When one fails, the others are stopped (SIGTERM: the world writes its
//! complete trials, the recorder closes its bag) and the attempt is over.

use anyhow::{anyhow, Context as _};
use std::io::{BufRead as _, Write as _};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

/// One node to start: its binary's name and its `-p` parameters.
pub struct NodeSpec {
    /// `world_node`, `agent_node`, `participant_node`, `recorder_node`.
    pub binary: &'static str,
    /// `name:=value` pairs after the common ones.
    pub params: Vec<String>,
}

/// How each node of an attempt ended.
pub struct AttemptEnd {
    /// `(binary, exit status)` in start order.
    pub statuses: Vec<(&'static str, ExitStatus)>,
    /// The first node that failed, if any.
    pub failed: Option<&'static str>,
}

/// The folder of the node binaries: this program's own (cargo builds them side by side).
pub fn bin_dir() -> anyhow::Result<PathBuf> {
    let exe = std::env::current_exe().context("where this program is")?;
    exe.parent().map(Path::to_path_buf).ok_or_else(|| anyhow!("{}: no folder", exe.display()))
}

/// Starts every node with `--ros-args --params-file experiment` and `common` then its own
/// parameters, logs in `logs/`, and waits until all have ended. `page_line` gets each line
/// the participant and live view nodes print (where their page and server are).
pub fn run_attempt(
    bins: &Path,
    (experiment, common): (&Path, &[String]),
    nodes: &[NodeSpec],
    logs: &Path,
    page_line: &(dyn Fn(&str) + Sync),
) -> anyhow::Result<AttemptEnd> {
    std::fs::create_dir_all(logs).with_context(|| format!("{}", logs.display()))?;
    let mut children: Vec<(&'static str, Child)> = Vec::with_capacity(nodes.len());
    for spec in nodes {
        match spawn(bins, experiment, common, spec, logs) {
            Ok(child) => children.push((spec.binary, child)),
            Err(e) => {
                stop_all(&mut children);
                return Err(e);
            }
        }
    }
    let readers: Vec<_> = children.iter_mut().filter_map(|(_, c)| c.stdout.take()).collect();
    std::thread::scope(|scope| {
        for out in readers {
            scope.spawn(move || {
                for line in std::io::BufReader::new(out).lines().map_while(Result::ok) {
                    page_line(&line);
                }
            });
        }
        watch(children)
    })
}

fn spawn(bins: &Path, experiment: &Path, common: &[String], spec: &NodeSpec, logs: &Path) -> anyhow::Result<Child> {
    let binary = bins.join(spec.binary);
    if !binary.is_file() {
        return Err(anyhow!("{}: not found; build the nodes first (cargo build --release --bins)", binary.display()));
    }
    let log_path = logs.join(format!("{}.log", spec.binary));
    let mut log = std::fs::File::create(&log_path).with_context(|| format!("{}", log_path.display()))?;
    let mut cmd = Command::new(&binary);
    cmd.arg("--ros-args").arg("--params-file").arg(experiment);
    for p in common.iter().chain(&spec.params) {
        cmd.arg("-p").arg(p);
    }
    // The command line heads its log, so that a log says how its node was started.
    writeln!(log, "# {cmd:?}").with_context(|| format!("{}", log_path.display()))?;
    let prints = matches!(spec.binary, "participant_node" | "live_view_node");
    let stdout = if prints { Stdio::piped() } else { Stdio::from(log.try_clone()?) };
    cmd.stdin(Stdio::null()).stdout(stdout).stderr(Stdio::from(log));
    cmd.spawn().with_context(|| format!("starting {}", binary.display()))
}

/// Waits for every child; the first failure stops the rest.
fn watch(mut children: Vec<(&'static str, Child)>) -> anyhow::Result<AttemptEnd> {
    let mut statuses: Vec<Option<ExitStatus>> = vec![None; children.len()];
    let mut failed = None;
    while statuses.iter().any(Option::is_none) {
        for (i, (binary, child)) in children.iter_mut().enumerate() {
            if statuses[i].is_some() {
                continue;
            }
            if let Some(status) = child.try_wait().with_context(|| format!("waiting for {binary}"))? {
                statuses[i] = Some(status);
                if !status.success() && failed.is_none() {
                    log::warn!("{binary} ended with {status}: stopping the other nodes");
                    failed = Some(*binary);
                }
            }
        }
        if failed.is_some() {
            stop_all(&mut children);
            for (i, (_, child)) in children.iter_mut().enumerate() {
                if statuses[i].is_none() {
                    statuses[i] = Some(child.wait()?);
                }
            }
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let statuses = children.iter().zip(statuses).filter_map(|((b, _), s)| s.map(|s| (*b, s))).collect();
    Ok(AttemptEnd { statuses, failed })
}

/// SIGTERM to every child still running, then SIGKILL to those still running after 10 s.
fn stop_all(children: &mut [(&'static str, Child)]) {
    for (_, child) in children.iter_mut() {
        if matches!(child.try_wait(), Ok(None)) {
            if let Some(pid) = rustix::process::Pid::from_raw(child.id() as i32) {
                let _ = rustix::process::kill_process(pid, rustix::process::Signal::TERM);
            }
        }
    }
    let until = Instant::now() + Duration::from_secs(10);
    while Instant::now() < until && children.iter_mut().any(|(_, c)| matches!(c.try_wait(), Ok(None))) {
        std::thread::sleep(Duration::from_millis(50));
    }
    for (_, child) in children.iter_mut() {
        if matches!(child.try_wait(), Ok(None)) {
            let _ = child.kill();
        }
    }
}
