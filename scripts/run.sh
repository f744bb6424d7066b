#!/usr/bin/env bash
# Sets up everything and runs the main job: the viewer on the bundled models.
#   scripts/run.sh [flowstep view options...]
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)" --target flowstep
exec ./build/flowstep view "$@"
