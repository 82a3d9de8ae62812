#!/usr/bin/env bash
# The fault matrix (configs/scenarios/faults.json): every fault for Ours+, Ours, the open-loop baseline and the
# stable AC, 3 seeds each from the main job's checkpoints; then re-renders results/REPORT.md.
set -euo pipefail
cd "$(dirname "$0")/.."
MAIN=outputs/reproduce
OUT=outputs/faults
source scripts/lib.sh
[ -d "$MAIN/bench_paper40" ] || { echo "run 'make reproduce' first"; exit 1; }
rm -rf "$OUT"; mkdir -p "$OUT/logs"; : > "$OUT/timings.txt"
pick() { local out=() s; for s in 1 2 3; do out+=("$MAIN/$1/seed$s$2"); done; (IFS=,; echo "${out[*]}"); }
P=/checkpoints/last/pretrained_model
stage "benchmark: fault matrix (15 sensor faults + a rigid tool; 3 seeds)" $BIN/adaptive-wiping-bench run \
  --method "Ours+ (24 demos, 24 novel sponges, 10 Hz, exploration ranges)=$(pick ours_multisponge $P)" \
  --method "Ours (paper recipe: 8 demos, one sponge, 2.5 Hz)=$(pick ours_paper $P)" \
  --method "Baseline (open loop, Aoyama et al.)=$(pick baseline_open_loop $P)" \
  --method "AC (stable variant, ours)=$(pick ac_stable '')" \
  --scenarios configs/scenarios/faults.json --trace-episodes 0 --output "$OUT/bench"
stage "report" scripts/report.sh
