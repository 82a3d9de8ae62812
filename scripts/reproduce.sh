#!/usr/bin/env bash
# The main job: data -> sponge pre-training -> policy training (lerobot-train, 5 seeds per method) -> the
# paper's 40 scenarios for Ours, the baselines and our multi-sponge configuration -> results/REPORT.md.
# QUICK=1: small schedules and one seed (a first look; report under outputs/quick/report).
set -euo pipefail
cd "$(dirname "$0")/.."
QUICK=${QUICK:-0}
if [ "$QUICK" = 1 ]; then
  EPISODES=200; PRE_STEPS=1250; STEPS_25=800; STEPS_10=800; SEEDS="1"; OUT=outputs/quick; REPORT=outputs/quick/report
else
  EPISODES=1000; PRE_STEPS=6250; STEPS_25=2500; STEPS_10=2500; SEEDS="1 2 3 4 5"; OUT=outputs/reproduce; REPORT=${REPORT:-results}
fi
source scripts/lib.sh
ENC="$OUT/pretrain/checkpoints/last/pretrained_model"; export ENC OUT
rm -rf "$OUT"; mkdir -p "$OUT/logs"; : > "$OUT/timings.txt"
[ "$QUICK" = 1 ] || rm -rf outputs/ablations outputs/faults  # they build on this run
T0=$(date +%s)

DATA=data/exploration_${EPISODES}
if [ ! -d "$DATA" ]; then
  stage "exploration dataset: $EPISODES domain-randomised sponges" \
    $BIN/adaptive-wiping-data exploration --root "$DATA" --num-episodes "$EPISODES" --num-workers 2 --seed 0
fi
novel_demos() {  # NAME FPS N: N demonstrations with the first N novel sponges (none is a named preset)
  [ -d "data/$1" ] || $BIN/adaptive-wiping-data demos --root "data/$1" --repo-id "local/$1" --sponges "novel:$3" \
    --num-episodes "$3" --fps "$2" --no-record-command > /dev/null
}
stage "multi-sponge demonstrations: 24 novel sponges at 10 Hz" novel_demos demos_novel24_10hz 10 24
stage "sponge VAE pre-training (lerobot-train, $PRE_STEPS steps)" quiet $BIN/lerobot-train \
  --config_path=configs/pretrain_sponge_vae.json --dataset.root="$DATA" --steps=$PRE_STEPS \
  --save_freq=$PRE_STEPS --output_dir="$OUT/pretrain"
stage "latent report (10 named sponges, deployment sensor)" bash -c \
  "$PY -m lerobot_adaptive_wiping.analysis --checkpoint $ENC > $OUT/latent.json && cat $OUT/latent.json"

JOBFILE="$OUT/train_jobs.txt"; : > "$JOBFILE"
for s in $SEEDS; do
  echo "ours_paper configs/train_policy_paper_2.5hz.json $s --steps=$STEPS_25 --save_freq=$STEPS_25" >> "$JOBFILE"
  echo "baseline_open_loop configs/train_baseline_open_loop_2.5hz.json $s --steps=$STEPS_25 --save_freq=$STEPS_25" >> "$JOBFILE"
  echo "ours_multisponge configs/train_policy_multisponge_10hz.json $s --steps=$STEPS_10 --save_freq=$STEPS_10" >> "$JOBFILE"
done
stage "policy training: Ours (paper), Baseline (open loop), Ours+ (multi-sponge); seeds $SEEDS" train_all "$JOBFILE"
build_ac() {  # one process for all (each python start-up costs ~8 s)
  $PY - "$OUT" $SEEDS <<'PYEOF'
import sys
from lerobot_adaptive_wiping.baselines.__main__ import build_admittance
out = sys.argv[1]
for s in sys.argv[2:]:
    for v in ("paper", "stable"):
        build_admittance(f"{out}/ours_paper/seed{s}/checkpoints/last/pretrained_model", f"{out}/ac_{v}/seed{s}", v)
PYEOF
}
stage "admittance baselines (planar motion of each Ours seed)" build_ac

glob() { echo "$OUT/$1/seed*/checkpoints/last/pretrained_model"; }
METHODS=(
  --method "Ours (paper recipe: 8 demos, one sponge, 2.5 Hz)=$(glob ours_paper)"
  --method "Ours+ (24 demos, 24 novel sponges, 10 Hz, exploration ranges)=$(glob ours_multisponge)"
  --method "Baseline (open loop, Aoyama et al.)=$(glob baseline_open_loop)"
  --method "AC (Eq. 8 as written)=$OUT/ac_paper/seed*"
  --method "AC (stable variant, ours)=$OUT/ac_stable/seed*"
)
stage "benchmark: the paper's 40 scenarios" $BIN/adaptive-wiping-bench run "${METHODS[@]}" \
  --scenarios configs/scenarios/paper_40.json --output "$OUT/bench_paper40"
stage "benchmark: unseen sponges and surfaces (20 scenarios)" $BIN/adaptive-wiping-bench run \
  --method "Ours (paper recipe: 8 demos, one sponge, 2.5 Hz)=$(glob ours_paper)" \
  --method "Ours+ (24 demos, 24 novel sponges, 10 Hz, exploration ranges)=$(glob ours_multisponge)" \
  --scenarios configs/scenarios/unseen.yaml --output "$OUT/bench_unseen"
printf '%-70s %5d s\n' "total before the report" "$(( $(date +%s) - T0 ))" >> "$OUT/timings.txt"
if [ "$QUICK" = 1 ]; then
  stage "report" $BIN/adaptive-wiping-bench report --main "$OUT/bench_paper40" --unseen "$OUT/bench_unseen" \
    --timings "$OUT/timings.txt" --output "$REPORT"
else
  stage "report" env MAIN="$OUT" REPORT="$REPORT" scripts/report.sh
fi
echo; cat "$OUT/timings.txt"; echo "total $(( $(date +%s) - T0 )) s; report: $REPORT/REPORT.md"
