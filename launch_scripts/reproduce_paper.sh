#!/usr/bin/env bash
# Reproduces the paper's simulations offline (no ROS needed): every experiment of config/,
# its summary table and figures, the trial-1 policy values (Fig. S1, S5) and the leader's
# signalling sweep (Fig. 7B).
# Usage: launch_scripts/reproduce_paper.sh [OUT_DIR [EXPERIMENT ...]]   (default: all of config/)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/paper}
shift || true
experiments=("$@")
if [ ${#experiments[@]} -eq 0 ]; then
  experiments=(sim1_leaderless sim1_no_interactive_inference sim2_leader_red sim2_leader_blue sim2_no_epistemic sim1_changes_of_mind)
fi
bin=target/release/interactive_inference
[ -x "$bin" ] || cargo build --release --offline -j2
mkdir -p "$out"
for exp in "${experiments[@]}"; do
  [ -f "config/$exp.yaml" ] || { echo "no such experiment: config/$exp.yaml" >&2; exit 2; }
  echo "== $exp"
  "$bin" simulate --config "config/$exp.yaml" --out "$out/$exp" --force
  "$bin" summarize "$out/$exp" > "$out/$exp/summary.txt"
  tail -n 6 "$out/$exp/summary.txt"
  "$bin" plot "$out/$exp" --out "$out/$exp/figures" > /dev/null
done
"$bin" policy-values --config config/sim1_leaderless.yaml --agent 1 > "$out/fig_s1_policy_values_white.txt"
"$bin" policy-values --config config/sim1_leaderless.yaml --agent 2 > "$out/fig_s1_policy_values_grey.txt"
"$bin" policy-values --config config/sim2_leader_red.yaml --agent 1 > "$out/fig_s5_policy_values_leader.txt"
"$bin" policy-values --config config/sim2_leader_red.yaml --agent 1 --sweep > "$out/fig_7b_signalling_sweep.txt"
echo
echo "figures: $out/*/figures/*.svg (and .png); tables: $out/*/summary.txt, $out/fig_*.txt"
