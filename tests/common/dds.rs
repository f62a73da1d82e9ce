//! Helpers of the DDS tests: the isolation check, node processes that die with the test, the
//! Python peers, offline reference runs.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

/// Every DDS test calls this before it starts anything that opens a participant.
pub fn assert_isolated() {
    assert!(
        interactive_inference::nodes::only_loopback(),
        "refusing to open a DDS participant: interfaces other than lo are visible; run the tests under launch_scripts/isolated"
    );
}

/// Child processes killed when the test ends, however it ends.
pub struct Killer(pub Vec<Child>);

impl Drop for Killer {
    fn drop(&mut self) {
        for c in &mut self.0 {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The venv's Python (`II_PYTHON` overrides).
pub fn python() -> PathBuf {
    let p = std::env::var_os("II_PYTHON").map(PathBuf::from).unwrap_or_else(|| root().join(".venv/bin/python"));
    assert!(p.exists(), "{} is missing: run launch_scripts/setup.sh", p.display());
    p
}

/// `bin --ros-args --params-file config -p …` on `domain`; stderr piped only when asked.
pub fn node(bin: &str, domain: u16, config: &Path, params: &[String], log: &str, pipe_stderr: bool) -> Child {
    assert_isolated();
    Command::new(bin)
        .env("ROS_DOMAIN_ID", domain.to_string())
        .env("RUST_LOG", log)
        .arg("--ros-args")
        .arg("--params-file")
        .arg(config)
        .args(params.iter().flat_map(|p| ["-p".to_string(), p.clone()]))
        .stdout(Stdio::null())
        .stderr(if pipe_stderr { Stdio::piped() } else { Stdio::inherit() })
        .spawn()
        .expect("node starts")
}

/// A Python stand-in peer (`tests/peers/cyclone_peer.py ARGS`) on `domain`, stdout piped.
pub fn peer(domain: u16, args: &[&str]) -> Child {
    assert_isolated();
    Command::new(python())
        .env("PEER_DOMAIN", domain.to_string())
        .arg(root().join("tests/peers/cyclone_peer.py"))
        .args(args)
        .stdout(Stdio::piped())
        .spawn()
        .expect("python peer starts")
}

/// A ROS 2 stand-in peer: the Python Cyclone binding, or a native one of
/// `launch_scripts/build_peers.sh` (Cyclone DDS 0.10 C, Fast DDS 2.9 C++).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PeerKind {
    /// `tests/peers/cyclone_peer.py` (pip `cyclonedds`, what rclpy on rmw_cyclonedds uses).
    PythonCyclone,
    /// `target/peers/cyclone_peer` (Debian's Cyclone DDS 0.10, rmw_cyclonedds' series).
    CycloneC,
    /// `target/peers/fastdds_peer` (Debian's Fast DDS 2.9, rmw_fastrtps' library).
    FastDds,
}

/// A peer of `kind` with `args` on `domain`, stdout piped.
pub fn peer_of(kind: PeerKind, domain: u16, args: &[&str]) -> Child {
    let binary = match kind {
        PeerKind::PythonCyclone => return peer(domain, args),
        PeerKind::CycloneC => "cyclone_peer",
        PeerKind::FastDds => "fastdds_peer",
    };
    assert_isolated();
    let dir = std::env::var_os("II_PEERS_DIR").map(PathBuf::from).unwrap_or_else(|| root().join("target/peers"));
    let path = dir.join(binary);
    assert!(path.exists(), "{} is missing: run launch_scripts/build_peers.sh", path.display());
    Command::new(path)
        .env("PEER_DOMAIN", domain.to_string())
        .args(args)
        .stdout(Stdio::piped())
        .spawn()
        .expect("native peer starts")
}

/// A peer of `kind` in the white seat walks the perimeter route to red (UULLD) for 10 trials,
/// with the grey agent and the world started `lead` after it: the peer sees the world's
/// outcomes, the world applied its moves, and the grey agent follows it to red in at least 8.
pub fn peer_takes_the_white_seat(kind: PeerKind, domain: u16, lead: Duration) {
    assert_isolated();
    let out = std::env::temp_dir().join(format!("ii-native-seat-{domain}-{}", std::process::id()));
    let mut all =
        Killer(vec![peer_of(kind, domain, &["seat", "--seat", "white", "--path", "UULLD", "--trials", "10"])]);
    std::thread::sleep(lead);
    all.0.push(seat_node(env!("CARGO_BIN_EXE_agent_node"), domain, &[p("runs:=1"), p("trials:=10"), p("seat:=grey")]));
    all.0.push(seat_node(
        env!("CARGO_BIN_EXE_world_node"),
        domain,
        &[p("runs:=1"), p("trials:=10"), format!("out:={}", out.display())],
    ));
    let summary = finish(&mut all.0[0], Duration::from_secs(90));
    for c in all.0.iter_mut().skip(1) {
        finish(c, Duration::from_secs(30));
    }
    let v: serde_json::Value = serde_json::from_str(summary.trim()).expect("peer JSON");
    let csv = std::fs::read_to_string(out.join("trials.csv")).unwrap();
    let recorded: Vec<&str> = csv.lines().skip(1).map(|l| l.split(',').nth(2).unwrap_or("")).collect();
    let seen: Vec<&str> =
        v["outcomes"].as_array().unwrap().iter().map(|o| o["outcome"].as_str().unwrap_or("")).collect();
    assert_eq!(seen, recorded, "the peer saw the world's outcomes: {v}");
    let red = seen.iter().filter(|&&o| o == "red").count();
    assert!(red >= 8, "only {red} of 10 trials ended on red: {v}");
    assert!(
        csv.lines().skip(1).all(|l| l.contains(",19-18-17-14-9-10,")),
        "the world applied the peer's moves:\n{csv}"
    );
}

fn seat_node(bin: &str, domain: u16, params: &[String]) -> Child {
    node(bin, domain, &root().join("config/sim2_leader_red.yaml"), params, "warn,rustdds=error,ros2_client=off", false)
}

/// Waits for `child` at most `limit`.
pub fn wait_for(child: &mut Child, limit: Duration) -> ExitStatus {
    let deadline = Instant::now() + limit;
    loop {
        if let Some(s) = child.try_wait().expect("wait") {
            return s;
        }
        assert!(Instant::now() < deadline, "a participant did not finish in {limit:?}");
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Waits for a successful exit and returns what it printed.
pub fn finish(child: &mut Child, limit: Duration) -> String {
    let status = wait_for(child, limit);
    assert!(status.success(), "a participant exited with {status}");
    let mut out = String::new();
    use std::io::Read;
    if let Some(mut o) = child.stdout.take() {
        let _ = o.read_to_string(&mut out);
    }
    out
}

/// `trials.csv` of an offline `simulate` of `config` with `runs` × `trials`.
pub fn offline_trials(config: &Path, runs: &str, trials: &str, out: &Path) -> String {
    let status = Command::new(env!("CARGO_BIN_EXE_interactive_inference"))
        .env("RUST_LOG", "warn")
        .args(["simulate", "--runs", runs, "--trials", trials, "--config"])
        .arg(config)
        .arg("--out")
        .arg(out)
        .status()
        .unwrap();
    assert!(status.success());
    std::fs::read_to_string(out.join("trials.csv")).unwrap()
}

/// Strings for `-p` lists.
pub fn p(s: &str) -> String {
    s.to_string()
}

/// `analyze BAG --out OUT` (must succeed); returns the trials.csv it wrote.
pub fn analyze_bag(bag: &Path, out: &Path) -> String {
    let a = Command::new(env!("CARGO_BIN_EXE_interactive_inference"))
        .env("RUST_LOG", "warn")
        .arg("analyze")
        .arg(bag)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    assert!(a.status.success(), "{}", String::from_utf8_lossy(&a.stderr));
    std::fs::read_to_string(out.join("trials.csv")).unwrap()
}

/// What `tests/peers/read_bag.py` decoded from a bag with each reader (JSON).
pub fn read_bag(bag: &Path) -> serde_json::Value {
    let out = Command::new(python())
        .arg(root().join("tests/peers/read_bag.py"))
        .arg(bag)
        .arg(root().join("msg"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).expect("reader JSON")
}
