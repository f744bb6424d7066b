#!/usr/bin/env bash
# Regenerates the README's screenshots (docs/viewer_*.png) with the viewer's own capture, under Xvfb.
#   scripts/screenshots.sh [build-dir]
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build}"
data="${FLOWSTEP_DATA:-../shared/data}/bandai_namco_motiondataset_2/data"
view() { xvfb-run -a -s "-screen 0 1920x1080x24" "$build/flowstep" view --size 1280x720 "$@"; }
clip=$(mktemp --suffix .npz) walk=$(mktemp --suffix .npz)
trap 'rm -f "$clip" "$walk"' EXIT
"$build/flowstep" import "$data/dataset-2_walk_normal_024.bvh" -o "$clip"   # test-split clips
"$build/flowstep" import "$data/dataset-2_walk_feminine_025.bvh" -o "$walk"
view --script docs/scripts/drive.txt
view --script docs/scripts/compare.txt
view --script docs/scripts/author.txt
view --clip "$clip" --script docs/scripts/reconstruct.txt
view --clip "$walk" --script docs/scripts/playback.txt
