#!/usr/bin/env bash
# The main job: data -> sponge pre-training -> policy training (lerobot-train) -> first evaluation.
# QUICK=1 runs smaller schedules for a first look. Prints the time of every stage.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=.venv/bin/python
BIN=.venv/bin
export HF_HUB_OFFLINE=1 MUJOCO_GL=${MUJOCO_GL:-egl}
QUICK=${QUICK:-0}
if [ "$QUICK" = 1 ]; then EPISODES=200; PRE_STEPS=1250; POL_STEPS=1500; OUT=outputs/quick; else
  EPISODES=1000; PRE_STEPS=6250; POL_STEPS=6250; OUT=outputs/reproduce; fi
mkdir -p "$OUT"
T0=$(date +%s)
stage() { local s=$(date +%s); echo; echo "=== $1"; shift; "$@"; echo "--- $((  $(date +%s) - s )) s"; }
quiet() { "$@" > "$OUT/last.log" 2>&1 || { tail -40 "$OUT/last.log"; return 1; }; }

DATA=data/exploration_${EPISODES}
if [ ! -d "$DATA" ]; then
  stage "exploration dataset: $EPISODES domain-randomised sponges" \
    $BIN/adaptive-wiping-data exploration --root "$DATA" --num-episodes "$EPISODES" --num-workers 2 --seed 0
fi
rm -rf "$OUT/pretrain" "$OUT/policy_2.5hz" "$OUT/policy_10hz"
stage "sponge VAE pre-training (lerobot-train, $PRE_STEPS steps)" quiet $BIN/lerobot-train \
  --config_path=configs/pretrain_sponge_vae.json --dataset.root="$DATA" --steps=$PRE_STEPS \
  --save_freq=$PRE_STEPS --output_dir="$OUT/pretrain"
ENC="$OUT/pretrain/checkpoints/last/pretrained_model"
stage "latent report (10 named sponges, deployment sensor)" $PY -m lerobot_adaptive_wiping.analysis --checkpoint "$ENC"
for cfg in paper_2.5hz 10hz; do
  name=policy_${cfg#paper_}
  stage "policy training $cfg (lerobot-train, $POL_STEPS steps)" quiet $BIN/lerobot-train \
    --config_path=configs/train_policy_$cfg.json --policy.sponge_encoder_path="$ENC" --steps=$POL_STEPS \
    --save_freq=$POL_STEPS --output_dir="$OUT/$name"
  for surface in inclined low; do
    stage "first look: $name on the $surface table, 10 sponges" $PY benchmarks/policy_first_look.py \
      --checkpoint "$OUT/$name/checkpoints/last/pretrained_model" --surface $surface
  done
done
stage "select_action latency" $PY benchmarks/policy_latency.py --checkpoint "$OUT/policy_10hz/checkpoints/last/pretrained_model" --calls 10000
echo; echo "total $(( $(date +%s) - T0 )) s"
