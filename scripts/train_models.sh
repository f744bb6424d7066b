#!/usr/bin/env bash
# Trains the three shipped models on the Bandai Namco training split and exports them to assets/models.
#   scripts/train_models.sh [WORK_DIR]
# Two stages, the way the shipped models were made (README, "The shipped models"):
#   1. from scratch: 1200 optimizer steps (batch 32 windows x 40 frames), the three variants side by side;
#   2. trained further from stage 1's models (--init), with Gaussian noise on the history (--noise 0.05),
#      which makes long generation robust to its own small errors; MG 7000, SMG 5500, STMG 2200 steps.
# Each stage has a wall-time cap (STMG, the slowest, hits it first). Resumable: run the script again
# after an interruption and every variant continues from its checkpoint.
set -euo pipefail
cd "$(dirname "$0")/.."
work="${1:-build/train}"
data="${FLOWSTEP_DATA:-../shared/data}/bandai_namco_motiondataset_2"
mkdir -p "$work"
[[ -f "$work/bandai.npz" ]] ||
  ./build/flowstep dataset build --data "$data" --split "$data/TEST_SPLIT_proposed.txt" -o "$work/bandai.npz"

train() {  # variant steps nice minutes [options...]
  local name=$1 steps=$2 nice=$3 minutes=$4
  shift 4
  nice -n "$nice" ./build/flowstep-train train --cache "$work/bandai.npz" --variant "${name^^}" --steps "$steps" \
    --minutes "$minutes" --threads 1 --marker-dropout 0 --val-every 100 --checkpoint-minutes 4 --resume \
    --no-progress "$@" >> "$work/$name.out" 2>&1
}

# Stage 1.
for v in mg smg stmg; do
  [[ -f "$work/$v.stage1.safetensors" ]] && continue
  train "$v" 1200 0 70 -o "$work/$v.stage1.ckpt" --warmup 150 --seed 1 &
done
wait
for v in mg smg stmg; do
  [[ -f "$work/$v.stage1.safetensors" ]] || ./build/flowstep-train export --weights f32 "$work/$v.stage1.ckpt" -o "$work/$v.stage1.safetensors"
done

# Stage 2. MG and SMG are niced so that the kernel gives STMG a core of its own.
for spec in mg:7000:3 smg:5500:3 stmg:2200:0; do
  IFS=: read -r v steps nice <<<"$spec"
  train "$v" "$steps" "$nice" 86 -o "$work/$v.ckpt" --init "$work/$v.stage1.safetensors" --lr 5e-4 --warmup 100 \
    --noise 0.05 --seed 2 &
done
wait
for v in mg smg stmg; do
  ./build/flowstep-train export --weights int8 "$work/$v.ckpt" -o "assets/models/$v.safetensors"
  cp "$work/$v.csv" "assets/models/$v.train.csv"
  cp "$work/$v.stage1.csv" "assets/models/$v.stage1.train.csv" 2>/dev/null || true
done
