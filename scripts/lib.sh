# Shared by reproduce.sh and ablations.sh: stage timing, parallel lerobot-train runs, the sponge encoder.
PY=.venv/bin/python
BIN=.venv/bin
export HF_HUB_OFFLINE=1 MUJOCO_GL=${MUJOCO_GL:-egl} OMP_NUM_THREADS=1 MKL_NUM_THREADS=1
JOBS=${JOBS:-2}  # parallel training runs (one per core)

stage() {  # stage "title" command...: runs it, prints and records its time
  local _t0; _t0=$(date +%s); echo; echo "=== $1"; local title=$1; shift
  "$@"
  local dt=$(( $(date +%s) - _t0 )); echo "--- ${dt} s"; printf '%-70s %5d s\n' "$title" "$dt" >> "$OUT/timings.txt"
}

quiet() { "$@" > "$OUT/logs/last.log" 2>&1 || { tail -40 "$OUT/logs/last.log"; return 1; }; }

# train NAME CONFIG SEED [lerobot-train overrides...]: one run into $OUT/NAME/seedSEED, log in $OUT/logs.
train() {
  local name=$1 cfg=$2 seed=$3; shift 3
  local log="$OUT/logs/$name-seed$seed.log"
  rm -rf "$OUT/$name/seed$seed"
  if ! $BIN/lerobot-train --config_path="$cfg" --policy.sponge_encoder_path="$ENC" --seed="$seed" \
      --output_dir="$OUT/$name/seed$seed" "$@" > "$log" 2>&1; then
    echo "lerobot-train failed: $name seed $seed (log $log)"; tail -30 "$log"; return 1
  fi
  echo "  $name seed $seed: $(grep -oE 'step:[0-9K]+ .*loss:[0-9.]+' "$log" | tail -1 | grep -oE ' loss:[0-9.]+')"
}
export -f train
export OUT BIN ENC

# train_all JOBFILE: each line "NAME CONFIG SEED [overrides...]", $JOBS at a time.
train_all() { xargs -P "$JOBS" -L 1 -a "$1" bash -c 'train "$@"' _; }

ckpt() { echo "$OUT/$1/seed$2/checkpoints/last/pretrained_model"; }
