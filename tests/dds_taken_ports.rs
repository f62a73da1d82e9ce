//! A session still runs when the nodes' preferred user-traffic ports are taken (decision
//! 0022). RTPS computes a participant's unicast port from its participant id; when another
//! socket holds it (an ephemeral port of any process can, or another DDS stack's), RustDDS
//! binds any free port instead. Its SPDP data then named the real port, but its writers'
//! SEDP data named the computed one, so remote readers sent their ACKNACKs to the other
//! socket and never acknowledged the writers: sessions with a native peer timed out in
//! discovery. The vendored RustDDS now announces the bound port (PATCHED.md). Inside the
//! loopback-only namespace only.

mod common;

use common::dds::{assert_isolated, finish, node, p, root, Killer};
use std::net::UdpSocket;
use std::time::Duration;

const DOMAIN: u16 = 168;

/// RTPS's default user-traffic unicast port of participant `id` in [`DOMAIN`] (PB 7400,
/// DG 250, PG 2, d3 11).
fn user_unicast_port(id: u16) -> u16 {
    7400 + 250 * DOMAIN + 11 + 2 * id
}

#[test]
fn a_session_runs_when_every_node_has_to_take_another_port() {
    assert_isolated();
    // Held for the whole session: the three nodes take participant ids 0-2 (3 for luck).
    let blockers: Vec<UdpSocket> = (0..4)
        .map(|id| UdpSocket::bind(("0.0.0.0", user_unicast_port(id))).expect("the port is free before the test"))
        .collect();
    let out = std::env::temp_dir().join(format!("ii-taken-ports-{}", std::process::id()));
    let config = root().join("config/sim2_leader_red.yaml");
    let log = "warn,rustdds=error,ros2_client=off";
    let common = [p("runs:=1"), p("trials:=3"), p("discovery_timeout:=15.0")];
    let mut nodes = Killer(Vec::new());
    for seat in ["white", "grey"] {
        let mut params = common.to_vec();
        params.push(format!("seat:={seat}"));
        nodes.0.push(node(env!("CARGO_BIN_EXE_agent_node"), DOMAIN, &config, &params, log, false));
    }
    let mut world = common.to_vec();
    world.push(format!("out:={}", out.display()));
    nodes.0.push(node(env!("CARGO_BIN_EXE_world_node"), DOMAIN, &config, &world, log, false));
    for n in nodes.0.iter_mut() {
        finish(n, Duration::from_secs(60));
    }
    let csv = std::fs::read_to_string(out.join("trials.csv")).expect("trials.csv");
    assert_eq!(csv.lines().count(), 1 + 3, "three trials recorded:\n{csv}");
    // Nothing was ever sent to the ports the nodes could not have: all traffic went to the
    // ports they bound and announced.
    for b in &blockers {
        b.set_nonblocking(true).expect("nonblocking");
        let mut buf = [0u8; 2048];
        assert!(b.recv(&mut buf).is_err(), "a datagram reached the port held by the test: {:?}", b.local_addr());
    }
    let _ = std::fs::remove_dir_all(&out);
}
