#!/usr/bin/env bash
# Trains the three shipped models on the Bandai Namco training split and exports them to assets/models.
#   scripts/train_models.sh [STEPS] [WORK_DIR]
# Resumable: run it again after an interruption and every variant continues from its checkpoint.
# The three variants train side by side, one thread each, for the same number of optimizer steps
# (batch 32 windows x 40 frames), so they see the same amount of data.
set -euo pipefail
cd "$(dirname "$0")/.."
steps="${1:-1200}"
work="${2:-build/train}"
data="${FLOWSTEP_DATA:-../shared/data}/bandai_namco_motiondataset_2"
mkdir -p "$work"
[[ -f "$work/bandai.npz" ]] ||
  ./build/flowstep dataset build --data "$data" --split "$data/TEST_SPLIT_proposed.txt" -o "$work/bandai.npz"

for variant in MG SMG STMG; do
  name=$(tr '[:upper:]' '[:lower:]' <<<"$variant")
  ./build/flowstep-train train --cache "$work/bandai.npz" --variant "$variant" -o "$work/$name.ckpt" \
    --steps "$steps" --warmup 150 --minutes 70 --threads 1 --seed 1 --marker-dropout 0 \
    --val-every 100 --checkpoint-minutes 4 --resume --no-progress > "$work/$name.out" 2>&1 &
done
wait
for variant in mg smg stmg; do
  ./build/flowstep-train export "$work/$variant.ckpt" -o "assets/models/$variant.safetensors"
  cp "$work/$variant.csv" "assets/models/$variant.train.csv"
done
