#!/usr/bin/env bash
# SET=table4 (make ablations): Table IV, the paper's ablations (TCN layers 1/5, window 1/10, demonstrations
# 4/12). SET=ours (make ablations-ours): the ingredients and demonstration counts (8/16/24) of Ours+.
# SET=all: both. 3 training seeds each; the main job's runs are reused for the standard rows.
# Needs `make reproduce` first (its sponge encoder and runs); then re-renders results/REPORT.md.
set -euo pipefail
cd "$(dirname "$0")/.."
MAIN=outputs/reproduce
OUT=outputs/ablations
SEEDS=${SEEDS:-"1 2 3"}
SET=${SET:-table4}
case "$SET" in table4|ours|all) ;; *) echo "SET must be table4, ours or all, got '$SET'"; exit 2;; esac
want() { [ "$SET" = all ] || [ "$SET" = "$1" ]; }
STEPS=2500
source scripts/lib.sh
ENC="$MAIN/pretrain/checkpoints/last/pretrained_model"; export ENC OUT
[ -d "$ENC" ] && [ -d "$MAIN/bench_paper40" ] || { echo "run 'make reproduce' first (no $ENC)"; exit 1; }
mkdir -p "$OUT/logs"; touch "$OUT/timings.txt"
T0=$(date +%s)

demos() {  # NAME FPS N SPONGES
  [ -d "data/$1" ] || $BIN/adaptive-wiping-data demos --root "data/$1" --repo-id "local/$1" --sponges "$4" \
    --num-episodes "$3" --fps "$2" --no-record-command > /dev/null
}
make_demos() {
  demos demos_normal4_2.5hz 2.5 4 normal; demos demos_normal12_2.5hz 2.5 12 normal  # seed 0: nest the shipped 8
  demos demos_novel8_10hz 10 8 novel:24; demos demos_novel16_10hz 10 16 novel:24
  demos demos_novel24_2.5hz 2.5 24 novel:24
}
stage "ablation demonstrations (4/12 normal at 2.5 Hz; 8/16 novel at 10 Hz; 24 novel at 2.5 Hz)" make_demos

P=configs/train_policy_paper_2.5hz.json
M=configs/train_policy_multisponge_10hz.json
JOBFILE="$OUT/train_jobs.txt"; : > "$JOBFILE"
for s in $SEEDS; do
  c="--steps=$STEPS --save_freq=$STEPS"
  if want table4; then
    echo "layers1 $P $s $c --policy.tcn_layers=1" >> "$JOBFILE"
    echo "layers5 $P $s $c --policy.tcn_layers=5" >> "$JOBFILE"
    echo "window1 $P $s $c --policy.ft_window=1" >> "$JOBFILE"
    echo "window10 $P $s $c --policy.ft_window=10" >> "$JOBFILE"
    echo "demos4 $P $s $c --dataset.root=data/demos_normal4_2.5hz" >> "$JOBFILE"
    echo "demos12 $P $s $c --dataset.root=data/demos_normal12_2.5hz" >> "$JOBFILE"
  fi
  if want ours; then
    echo "novel8 $M $s $c --dataset.root=data/demos_novel8_10hz" >> "$JOBFILE"
    echo "novel16 $M $s $c --dataset.root=data/demos_novel16_10hz" >> "$JOBFILE"
    echo "novel24_2.5hz configs/train_policy_multisponge_2.5hz.json $s $c" >> "$JOBFILE"
    echo "novel24_demo_ranges $M $s $c --policy.ft_normalization_source=demonstrations --policy.clip_inputs=false" >> "$JOBFILE"
    echo "single_10hz configs/train_policy_10hz.json $s $c" >> "$JOBFILE"
  fi
done
stage "ablation training: $(wc -l < "$JOBFILE") lerobot-train runs" train_all "$JOBFILE"

seeds_of() {  # DIR NAME: the checkpoints of the ablation seeds
  local out=() s; for s in $SEEDS; do out+=("$1/$2/seed$s/checkpoints/last/pretrained_model"); done
  (IFS=,; echo "${out[*]}")
}
want table4 && stage "benchmark: Table IV ({low, high} x {normal, s2f1})" $BIN/adaptive-wiping-bench run \
  --method "standard=$(seeds_of $MAIN ours_paper)" \
  --method "layers 1=$(seeds_of $OUT layers1)" --method "layers 5=$(seeds_of $OUT layers5)" \
  --method "window 1=$(seeds_of $OUT window1)" --method "window 10=$(seeds_of $OUT window10)" \
  --method "demos 4=$(seeds_of $OUT demos4)" --method "demos 12=$(seeds_of $OUT demos12)" \
  --scenarios configs/scenarios/ablation_4.json --output "$OUT/bench"
want ours && stage "benchmark: Ours+ ingredients and demonstration counts (paper's 40 scenarios)" $BIN/adaptive-wiping-bench run \
  --method "Ours+ 24 demos (as in the main job)=$(seeds_of $MAIN ours_multisponge)" \
  --method "Ours+ 8 demos=$(seeds_of $OUT novel8)" --method "Ours+ 16 demos=$(seeds_of $OUT novel16)" \
  --method "Ours+ at 2.5 Hz (paper rate, demonstration ranges)=$(seeds_of $OUT novel24_2.5hz)" \
  --method "Ours+ with demonstration FT ranges, no clipping=$(seeds_of $OUT novel24_demo_ranges)" \
  --method "Ours, one sponge, at 10 Hz=$(seeds_of $OUT single_10hz)" \
  --method "Ours (paper recipe), same seeds=$(seeds_of $MAIN ours_paper)" \
  --output "$OUT/bench_ingredients"
printf '%-70s %5d s\n' "ablations ($SET) total" "$(( $(date +%s) - T0 ))" >> "$OUT/timings.txt"
stage "report (with Table IV)" scripts/report.sh
cat "$OUT/timings.txt"
