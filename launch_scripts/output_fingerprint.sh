#!/usr/bin/env bash
# output_fingerprint.sh OUT_DIR [BIN]: writes every deterministic output of the CLI into
# OUT_DIR, so that a refactor can be checked byte for byte against the outputs recorded
# before it:
#
#   launch_scripts/output_fingerprint.sh /tmp/before      # on the old revision
#   launch_scripts/output_fingerprint.sh /tmp/after       # on the new one
#   diff -r /tmp/before /tmp/after && echo identical
#
# Covers, for every config of config/ and several seeds: simulate's trials.csv, steps.jsonl,
# first_step_values.csv and signalling_sweep.csv, manifest.json without its command and git
# revision, the bag's MCAP bytes and metadata.yaml, analyze of the bag, summarize, the figures
# of the full batch; plus policy-values and replay-trace of every golden trace; the fits
# (fit, fit-compare, fit-recovery, small filters) of the Sim 1 and Sim 2 bags. Offline only
# (no DDS).
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:?usage: output_fingerprint.sh OUT_DIR [BIN]}
bin=${2:-target/release/interactive_inference}
[ -x "$bin" ] || { echo "no binary at $bin: build first" >&2; exit 2; }
bin=$(realpath "$bin")
mkdir -p "$out"
export RUST_LOG=error
for cfg in config/*.yaml; do
  name=$(basename "$cfg" .yaml)
  for seed in default 1 7 424242; do
    dir="$out/$name/seed_$seed"
    seed_args=()
    [ "$seed" = default ] || seed_args=(--seed "$seed")
    "$bin" simulate --config "$cfg" --out "$dir" --runs 6 --steps --bag "$dir/bag" --bag-start 1 "${seed_args[@]}" >/dev/null
    # The manifest names the command line and the build's git revision: drop those two.
    python3 -c 'import json,sys; m=json.load(open(sys.argv[1])); m.pop("command"); m.pop("git_revision"); print(json.dumps(m, indent=1, sort_keys=True))' \
      "$dir/manifest.json" > "$dir/manifest.stable.json"
    rm "$dir/manifest.json"
    # (the printed paths name OUT_DIR: written as OUT, so that two fingerprints compare)
    "$bin" analyze "$dir/bag" --out "$dir/analysis" | sed "s#$out#OUT#g" > "$dir/analysis.txt"
    "$bin" summarize "$dir" | sed "s#$out#OUT#g" > "$dir/summary.txt"
  done
  # The full default batch, with its figures.
  "$bin" simulate --config "$cfg" --out "$out/$name/full" >/dev/null
  rm "$out/$name/full/manifest.json"
  # (figures name the directory they plot: plotted from inside OUT_DIR, so two compare)
  (cd "$out" && "$bin" plot "$name/full" --out "$name/full/figures" >/dev/null)
done
for agent in 1 2; do
  for cfg in config/sim1_leaderless.yaml config/sim2_leader_red.yaml; do
    "$bin" policy-values --config "$cfg" --agent "$agent" > "$out/policy_values_$(basename "$cfg" .yaml)_$agent.txt"
  done
done
"$bin" policy-values --config config/sim2_leader_red.yaml --agent 1 --sweep > "$out/sweep_sim2.txt"
for trace in tests/fixtures/trace_*.json; do
  "$bin" replay-trace "$trace" > "$out/replay_$(basename "$trace" .json).txt"
done
# The fits, on the default-seed bags written above (small filters, so that this stays quick).
filter=(--particles 16 --islands 4 --grid 9)
for name in sim1_leaderless sim2_leader_red; do
  bag="$out/$name/seed_default/bag"
  for seat in white grey; do
    "$bin" fit "$bag" --seat "$seat" "${filter[@]}" --out "$out/fits/$name/$seat" >/dev/null
  done
  "$bin" fit "$bag" --seat white --params alpha,eta "${filter[@]}" --out "$out/fits/$name/alpha_eta" >/dev/null
done
"$bin" fit-compare "$out/sim2_leader_red/seed_default/bag" "$out/sim2_leader_red/seed_1/bag" --seat white \
  "${filter[@]}" --out "$out/fits/compare" >/dev/null
"$bin" fit-recovery --config config/sim2_leader_red.yaml --seat white --participants 3 "${filter[@]}" \
  --out "$out/fits/recovery" >/dev/null
# (the fits name the bags they read, under OUT_DIR: written as OUT)
# (and recovery.json's wall-clock seconds: dropped)
python3 -c 'import json,sys; p=sys.argv[1]; m=json.load(open(p)); m.pop("seconds"); json.dump(m, open(p, "w"), indent=1, sort_keys=True)' \
  "$out/fits/recovery/recovery.json"
find "$out/fits" -type f \( -name '*.json' -o -name '*.csv' -o -name '*.md' \) -exec sed -i "s#$out#OUT#g" {} +
echo "fingerprint written to $out ($(find "$out" -type f | wc -l) files)"
