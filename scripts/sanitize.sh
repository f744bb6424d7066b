#!/usr/bin/env bash
# The unit tests built with AddressSanitizer and UndefinedBehaviorSanitizer (GCC), run once: any
# report fails the run. Not part of scripts/test.sh: the sanitized build of flow/, app/ and tests/
# takes about as long as the whole normal build, which CI's budget does not have twice.
#   scripts/sanitize.sh [build dir (build-asan)] [ctest -R regex]
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build-asan}"
flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFLOWSTEP_BUILD_VIEWER=OFF -DFLOWSTEP_BUILD_TRAINER=OFF \
  -DFLOWSTEP_BUILD_BENCH=OFF -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_C_FLAGS="$flags" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" > /dev/null
nice cmake --build "$build" --target flowstep_tests -j"$(nproc)"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0" UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
nice ctest --test-dir "$build" -j"$(nproc)" --output-on-failure ${2:+-R "$2"}
