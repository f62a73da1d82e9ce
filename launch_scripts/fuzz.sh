#!/usr/bin/env bash
# Fuzz every way untrusted bytes enter the tools (issue 9): builds the targets in fuzz/ with
# cargo-fuzz on the stable toolchain (coverage-guided libFuzzer, no sanitizer, overflow checks
# on), seeds them from the shipped configs, a small simulated bag and trimmed golden traces,
# runs each for a set time and prints executions and crashes per target.
#
#   launch_scripts/fuzz.sh [SECONDS_PER_TARGET] [TARGET...]     (default 60 s, all targets)
#   FUZZ_KEEP=1 launch_scripts/fuzz.sh ...                      also merge new finds into fuzz/corpus
#                                                               (under 4 KiB, each adding an edge)
#
# Needs `cargo install cargo-fuzz`. No target opens a socket; nothing here needs isolation.
# Crashes are written to fuzz/artifacts/<target>/; copy a fixed one into fuzz/regressions/<target>/
# so tests/fuzz_corpora.rs replays it on every test run.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
all=(config ros_args messages mcap trace)
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=("${all[@]}")
case "$seconds" in ''|*[!0-9]*) echo "fuzz.sh: SECONDS_PER_TARGET = '$seconds' is not a whole number" >&2; exit 2;; esac
command -v cargo-fuzz >/dev/null || { echo "fuzz.sh: cargo-fuzz is missing: cargo install cargo-fuzz" >&2; exit 2; }

export CARGO_BUILD_JOBS=${CARGO_BUILD_JOBS:-2}
# Optimised, with debug assertions and overflow checks (-a): an overflow is a crash too.
(cd fuzz && cargo fuzz build -s none -O -a)
cargo build --release --locked --offline -j2 --bin interactive_inference
bin=fuzz/target/x86_64-unknown-linux-gnu/release
work=fuzz/target/work
seeds=fuzz/target/seeds
rm -rf "$seeds"
mkdir -p "$seeds"/{config,ros_args,messages,mcap,trace} "$work"

# Seeds: every shipped config; command lines as the nodes get them (NUL between arguments).
cp config/*.yaml "$seeds/config/"
args() { printf '%s\0' "$@" > "$seeds/ros_args/$1"; }
args world --ros-args -r __node:=world -p step_timeout:=5.0 -p out:=out/w --params-file config/sim2_leader_red.yaml
args agent --ros-args -p seat:=1 -p partner:=model -p white.alpha:=2.0 -p world_timeout:=30.0
args names --ros-args -r __ns:=/lab -r world_state:=/x/state -p experiment.trials:=3 -e

# A two-trial bag, its MCAP as one seed and each message payload as another.
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
target/release/interactive_inference simulate --config config/sim2_leader_red.yaml \
  --runs 1 --trials 2 --out "$tmp/run" --bag "$tmp/bag" >/dev/null
cp "$tmp"/bag/*.mcap "$seeds/mcap/"
# The same bag chunked as Foxglove and the mcap CLI write it (needs the venv of setup.sh).
if [ -x .venv/bin/python ]; then
  for c in none zstd lz4; do
    .venv/bin/python tests/peers/rechunk_bag.py "$tmp/bag" "$tmp/bag_$c" "$c"
    cp "$tmp/bag_$c/bag_0.mcap" "$seeds/mcap/chunked_$c.mcap"
  done
fi
python3 - "$tmp"/bag/*.mcap "$seeds/messages" <<'EOF'
import struct, sys, pathlib
data, out = pathlib.Path(sys.argv[1]).read_bytes(), pathlib.Path(sys.argv[2])
pos, n, seen = 8, 0, set()
while pos + 9 <= len(data):
    op, length = data[pos], struct.unpack_from("<Q", data, pos + 1)[0]
    body = data[pos + 9 : pos + 9 + length]
    if op == 0x05:  # Message: channel u16, sequence u32, log time u64, publish time u64, data
        channel = struct.unpack_from("<H", body)[0]
        payload = body[22:]
        if (channel, len(payload)) not in seen:
            seen.add((channel, len(payload)))
            (out / f"channel{channel}_{n}.cdr").write_bytes(payload)
            n += 1
    pos += 9 + length
EOF
# Golden traces cut to their first trial (the target replays traces of up to 3 trials).
python3 - tests/fixtures/trace_*.json "$seeds/trace" <<'EOF'
import json, sys, pathlib
*files, out = sys.argv[1:]
for f in files:
    t = json.loads(pathlib.Path(f).read_text())
    t["trials"], t["n_trials"] = t["trials"][:1], 1
    (pathlib.Path(out) / pathlib.Path(f).name).write_text(json.dumps(t))
EOF

printf '%-10s %8s %12s %9s %8s %8s\n' target seconds executions exec/s corpus crashes
status=0
for t in "${targets[@]}"; do
  mkdir -p "$work/$t" "fuzz/corpus/$t" "fuzz/artifacts/$t"
  log=$work/$t.log
  rc=0
  before=$(find "fuzz/artifacts/$t" -type f | wc -l)
  started=$(date +%s)
  "$bin/$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="fuzz/artifacts/$t/" "$work/$t" "fuzz/corpus/$t" "$seeds/$t" >"$log" 2>&1 || rc=$?
  # A crash ends the run before libFuzzer's final stats: then its last status line counts.
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  [ -n "$execs" ] || execs=$(sed -n 's/^#\([0-9]*\).*/\1/p' "$log" | tail -n 1)
  took=$(( $(date +%s) - started ))
  crashes=$(( $(find "fuzz/artifacts/$t" -type f | wc -l) - before ))
  [ "$rc" -eq 0 ] || crashes=$(( crashes > 0 ? crashes : 1 ))
  corpus=$(find "$work/$t" "fuzz/corpus/$t" -type f | wc -l)
  printf '%-10s %8s %12s %9s %8s %8s\n' "$t" "$took" "${execs:-?}" \
    "$(( ${execs:-0} / (took > 0 ? took : 1) ))" "$corpus" "$crashes"
  if [ "$rc" -ne 0 ]; then status=1; grep -m 3 -E 'panicked|ERROR|SUMMARY' "$log" >&2 || true; fi
  if [ "${FUZZ_KEEP:-0}" = 1 ]; then
    # Keep the corpus small: inputs under 4 KiB, and only those adding an edge (no counters).
    small=$work/$t.small
    rm -rf "$small"; mkdir -p "$small"
    find "$work/$t" -type f -size -4k -exec cp {} "$small/" +
    "$bin/$t" -merge=1 -use_counters=0 -use_value_profile=0 -timeout=10 -rss_limit_mb=2048 \
      "fuzz/corpus/$t" "$small" >/dev/null 2>&1
  fi
done
exit "$status"
