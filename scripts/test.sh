#!/usr/bin/env bash
# Sets up everything and runs the whole test suite (the README's test command; .ci/run calls it).
#   scripts/test.sh [build-dir]
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build}"
bash scripts/install-deps.sh
bash scripts/check-format.sh
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DFLOWSTEP_BUILD_VIEWER=ON -DFLOWSTEP_BUILD_TRAINER=ON -DFLOWSTEP_BUILD_BENCH=ON -DFLOWSTEP_WERROR=ON
cmake --build "$build" -j"$(nproc)"
# The viewer tests need a display: run the suite under a virtual X server.
xvfb-run -a -s "-screen 0 1920x1080x24" ctest --test-dir "$build" --output-on-failure -j"$(nproc)"
# The readers' and the command line's tests again, built with ASan and UBSan (scripts/sanitize.sh).
bash scripts/sanitize.sh --readers
# The readers' fuzz targets, 20 s each, when clang is installed (a separate, sanitized build of the
# readers only; scripts/fuzz.sh).
bash scripts/fuzz.sh 20
