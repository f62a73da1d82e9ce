#!/usr/bin/env bash
# Starts the maze world and both agents as separate ROS 2 processes (no ROS installation
# needed: the nodes are pure Rust over DDS), all inside a loopback-only network namespace.
# With BAG=DIR, a recorder also writes the session into the rosbag2 bag DIR.
# Usage: [BAG=DIR] launch_scripts/run_distributed.sh CONFIG [OUT_DIR] [-p name:=value ...]
#   e.g. BAG=out/dds/bag launch_scripts/run_distributed.sh config/sim2_leader_red.yaml out/dds -p runs:=1
set -euo pipefail
cd "$(dirname "$0")/.."
config=${1:?usage: [BAG=DIR] run_distributed.sh CONFIG [OUT_DIR] [-p name:=value ...]}
out=${2:-out/distributed}
shift $(( $# >= 2 ? 2 : 1 ))
bin=target/release
[ -x "$bin/world_node" ] || cargo build --release --offline -j2 --bins
export ROS_DOMAIN_ID=${ROS_DOMAIN_ID:-42}
export RUST_LOG=${RUST_LOG:-info,rustdds=error,ros2_client=off}
exec launch_scripts/isolated bash -c '
config=$1; out=$2; bin=$3; bag=$4; shift 4
pids=()
observers=()
if [ -n "$bag" ]; then
  "$bin/recorder_node" --ros-args --params-file "$config" -p out:="$bag" "$@" & pids+=($!)
  observers=(-p observers:=1)  # the world and the agents wait for the recorder
fi
"$bin/agent_node" --ros-args --params-file "$config" -p seat:=white "${observers[@]}" "$@" & pids+=($!)
"$bin/agent_node" --ros-args --params-file "$config" -p seat:=grey "${observers[@]}" "$@" & pids+=($!)
status=0
"$bin/world_node" --ros-args --params-file "$config" -p out:="$out" "${observers[@]}" "$@" || status=$?
for pid in "${pids[@]}"; do
  wait "$pid" || status=$?
done
if [ "$status" != 0 ]; then
  echo "run_distributed: a node failed (exit status $status); see its error above" >&2
  exit "$status"
fi
echo "trials: $out/trials.csv, timing: $out/timing.txt${bag:+, bag: $bag}"
' run_distributed "$config" "$out" "$bin" "${BAG:-}" "$@"
