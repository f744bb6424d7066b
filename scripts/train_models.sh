#!/usr/bin/env bash
# Trains flowstep's models on the Bandai Namco training split and exports them to assets/models.
#   scripts/train_models.sh [WORK_DIR] [NAME ...]      NAME: a recipe below (default: all of them)
# Every recipe is one stage from scratch, 1 thread each, with MoGlow's frame dropout 0.1 and Gaussian
# noise of 0.05 sigma on the history (long generation then stays robust to its own small errors).
# Resumable: run it again after an interruption and each run continues from its checkpoint
# (--resume). To train further from a committed model, use flowstep-train train --init MODEL.
# Runs that share the machine with other work start in their own scheduling group (setsid), so
# `nice` orders them against each other and not against everything else.
set -euo pipefail
cd "$(dirname "$0")/.."
work="${1:-build/train}"
shift || true
data="${FLOWSTEP_DATA:-../shared/data}/bandai_namco_motiondataset_2"
steps="${FLOWSTEP_TRAIN_STEPS:-3000}"
minutes="${FLOWSTEP_TRAIN_MINUTES:-100}"
mkdir -p "$work"
[[ -f "$work/bandai.npz" ]] ||
  ./build/flowstep dataset build --data "$data" --split "$data/TEST_SPLIT_proposed.txt" -o "$work/bandai.npz"

# name: variant and options. The paper's models have no marker dropout (they never see a missing marker
# in training); the robust ones knock limbs (30 % of windows) and random subsets of 1-8 markers (30 %)
# out of the history. These are each model's first stage; the shipped files were trained further, stage by
# stage from their own weights (flowstep-train train --init FILE, or --resume of a checkpoint): docs/training.md
# has every stage, and each file's `training` record the commands of its last two. `stmg` here has the shared
# history encoder (stmg-shared's first stage); the shipped stmg's adds --encoder per_step --hidden 144
# --stgcn-channels 8.
declare -A recipe=(
  [mg]="--variant MG --marker-dropout 0"
  [smg]="--variant SMG --marker-dropout 0"
  [stmg]="--variant STMG --marker-dropout 0"
  [mg-robust]="--variant MG --marker-dropout 0.3 --max-markers 8 --limb-dropout 0.3"
  [stmg-robust]="--variant STMG --marker-dropout 0.3 --max-markers 8 --limb-dropout 0.3"
)
names=("$@")
((${#names[@]})) || names=(mg smg stmg mg-robust stmg-robust)

for name in "${names[@]}"; do
  [[ -n "${recipe[$name]:-}" ]] || { echo "train_models.sh: no recipe '$name'" >&2; exit 1; }
  # shellcheck disable=SC2086
  setsid nice -n 5 ./build/flowstep-train train --cache "$work/bandai.npz" ${recipe[$name]} -o "$work/$name.ckpt" \
    --steps "$steps" --minutes "$minutes" --warmup 150 --noise 0.05 --frame-dropout 0.1 --seed 1 --threads 1 \
    --val-every 100 --checkpoint-minutes 4 --resume --no-progress >> "$work/$name.out" 2>&1 &
done
wait
for name in "${names[@]}"; do
  [[ -f "$work/$name.ckpt" ]] || continue
  ./build/flowstep-train export --weights int8 "$work/$name.ckpt" -o "assets/models/$name.safetensors"
  # the training log as the shipped files keep it: a stage column, then the trainer's columns
  awk -F, -v OFS=, 'NR == 1 { print "stage", $0; next } { print 1, $0 }' "$work/$name.csv" > "assets/models/$name.train.csv"
done
