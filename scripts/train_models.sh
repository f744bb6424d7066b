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
# out of the history. The shipped robust files were trained this way from the paper models' files
# (--init assets/models/mg.safetensors, and stmg-shared's checkpoint; --lr 5e-4 --warmup 100 --seed 3).
# stmg-robust then had a second stage from its own weights (--lr 2.5e-4 --warmup 50 --seed 4, 8,000 steps).
# The tenth session: mg-robust stage 2 from its file (--init, --lr 2.5e-4 --warmup 50 --seed 5, 3,200 steps).
# and stmg-robust stage 3 from its file (--init, --lr 1.5e-4 --warmup 50 --seed 6, 2,600 steps).
# The shipped smg (format 2) is the smg recipe below with FLOWSTEP_TRAIN_STEPS=6500 FLOWSTEP_TRAIN_MINUTES=90.
# The tenth session trained it further: --init assets/models/smg.safetensors --lr 3e-4 --warmup 50 --seed 5 --steps 5000.
# The eleventh session (--warmup 50 each, two runs side by side): stmg-shared stage 3 from its file (--variant STMG
# --init assets/models/stmg-shared.safetensors --lr 5e-4 --seed 8, 5,800 steps) and mg-robust stage 3 (--init, --lr
# 1.5e-4 --seed 10, 2,345 steps at its 21-minute cap); stage 3 of MG (--lr 3e-4 --seed 11, 6,000) and SMG (--lr 1.5e-4
# --seed 9, 1,562 at its cap) were trained and not shipped (README, The models).
# The twelfth session (two runs side by side): stmg-shared stage 4 resumed its stage-3 checkpoint with its Adam state
# (--resume of that checkpoint, the cosine stretched to --steps 10800 with --lr 4e-4, --seed 13: 5,000 more steps), and
# stmg-robust stage 4 from its file (--init, --lr 1.5e-4 --warmup 50 --seed 14 --steps 3000, --limb-dropout 0.5); then
# mg-robust stage 4 resumed its stage-3 checkpoint (--resume, --lr 1.5e-4 --steps 6000 --seed 15, --threads 2).
# The thirteenth session (one thread each): mg-robust stage 5 resumed its stage-4 checkpoint (--resume, --lr 1.5e-4
# --steps 9000 --seed 17); MG stage 4 resumed its stage-3 checkpoint (--resume, --lr 3e-4 --steps 10000 --seed 16),
# and format-1 STMG stage 3 from its file (--init assets/models/stmg.safetensors --lr 3e-4 --seed 18 --steps 2100),
# neither shipped (README); stmg-robust stage 5 resumed its stage-4 checkpoint (--resume, --lr 1.5e-4 --steps 7000
# --seed 19, --limb-dropout 0.5). Checkpoints were chosen on the validation clips (flowstep dataset validation).
# The fourteenth: mg-robust stage 6 resumed its stage-5 checkpoint at the learning rate it had ended on (--resume,
# --lr 3e-5 --lr-final 0.25 --steps 12000 --seed 22: 10.8e-6 down to 7.5e-6, no jump); mg-shift and
# mg-shift-horizontal from scratch (2,000 steps each, beside a retrained mg at the same budget), not shipped (README).
# The sixteenth: mg-shift with --drift 0.1 and 0.3, and a planted shift (since taken out), from scratch at 2,000 steps
# beside mg retrained the same way, none shipped (README).
# The eighteenth (one thread each, side by side; every run adds --predictor 256 --predictor-lr 0.1 --drift 0.05 to
# the model's own recipe): mg-robust stage 7 from its file (--init, --lr 1e-4 --warmup 50 --seed 23 --steps 5000),
# stage 8 resumed it at the rate it had ended on (--resume, --lr 1e-5 --lr-final 0.5 --steps 8000 --seed 25);
# stmg-robust stage 7 from its file (--init, --lr 1e-4 --warmup 50 --seed 24 --steps 3000, --limb-dropout 0.5), stage 8
# resumed it the same way (--resume, --lr 1e-5 --lr-final 0.5 --steps 6000 --seed 26).
# The nineteenth (the same, plus the contact loss on a sample): stmg-robust stage 9 from its file (--init,
# --contact-loss 6 --contact-temperature 0.8 --lr 5e-5 --lr-final 0.2 --warmup 50 --seed 31 --steps 1000,
# --limb-dropout 0.5); mg-robust stage 9 from its file (--init, --contact-loss 2 --contact-temperature 0.8, the same
# schedule, --seed 32), resumed at the rate it had ended on (--resume, --lr 1e-5 --lr-final 0.5 --steps 1800 --seed 33).
# The twentieth: stmg-robust stage 10 from its stage-9 file (--init, --contact-loss 12 --contact-temperature 0.8
# --contact-unobserved --lr 5e-5 --lr-final 0.2 --warmup 50 --seed 42 --steps 2000, --limb-dropout 0.5).
# The twenty-first (the same, plus the loss on the model's own rollouts): stmg-robust stage 11 from its stage-10 file
# (--init, its contact options, --rollout-loss 12 --rollout-frames 16 --lr 5e-5 --lr-final 0.2 --warmup 50 --seed 41
# --steps 1000); mg-robust stage 10 from its stage-9 file (--init, its contact options, the same rollout options and
# schedule, --seed 47), resumed at the rate it had ended on (--resume, --lr 1e-5 --lr-final 0.5 --steps 1800 --seed 48),
# and its stage 11 from those weights (--init, --rollout-loss 24, --lr 3e-5 --lr-final 0.3 --seed 50 --steps 1000).
# stmg-shared stage 5 from its stage-4 file (--init, --rollout-loss 12 --rollout-frames 16 alone, --lr 5e-5
# --lr-final 0.2 --warmup 50 --seed 49 --steps 1000, --marker-dropout 0).
# stmg-robust stage 12 (the twenty-first session's last run, shipped by the twenty-second) from its stage-11 weights
# (--init, its contact options, --rollout-loss 24 --rollout-frames 16 --lr 3e-5 --lr-final 0.3 --seed 51 --steps 1000).
# The twenty-second: the paper's three got the rollout loss alone, still without marker dropout, each from its file
# (--init, --marker-dropout 0, --lr-final 0.2 --warmup 50 --rollout-frames 16 --rollout-loss 24): stmg stage 4
# (--lr 5e-5 --seed 61 --steps 1000), smg stage 4 (--lr 5e-5 --seed 63 --steps 1200), mg stage 5 (--lr 5e-5 --seed 62
# --steps 1500), then mg stage 6 from those weights (--init, --lr 3e-5 --lr-final 0.3 --seed 64 --steps 1000
# --rollout-loss 48 --rollout-frames 24) and stage 7 from its (--seed 65, --rollout-loss 96 --rollout-frames 32).
declare -A recipe=(
  [mg]="--variant MG --marker-dropout 0"
  [smg]="--variant SMG --marker-dropout 0"
  [stmg]="--variant STMG --marker-dropout 0"
  [mg-shift]="--variant MG --shift --marker-dropout 0"                        # diverges free-running (README)
  [mg-shift-horizontal]="--variant MG --shift-horizontal --marker-dropout 0"  # diverges free-running (README)
  [stmg-shift]="--variant STMG --shift --marker-dropout 0"   # retired: 137 of 138 walks diverged (git history)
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
  cp "$work/$name.csv" "assets/models/$name.train.csv"
done
