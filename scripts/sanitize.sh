#!/usr/bin/env bash
# Unit tests built with AddressSanitizer and UndefinedBehaviorSanitizer (GCC), run once: any report
# fails the run.
#   scripts/sanitize.sh [build dir (build-asan)] [ctest -R regex]
#       the whole unit-test suite (flowstep_tests), RelWithDebInfo
#   scripts/sanitize.sh --readers [build dir (build-asan-readers)]
#       the readers' and the command line's tests (flowstep_reader_tests: tests/io and tests/cli, with
#       the flowstep they run), at -O1 without debug info so that the build fits CI: scripts/test.sh
#       runs this one
set -euo pipefail
cd "$(dirname "$0")/.."
readers=0
if [[ "${1:-}" == "--readers" ]]; then
  readers=1
  shift
fi
build="${1:-$( ((readers)) && echo build-asan-readers || echo build-asan)}"
flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
if ((readers)); then
  # GCC's AVX-512 intrinsics warn "used uninitialized" at -O1 (Eigen's transposes; the false
  # positive the main build silences as -Wmaybe-uninitialized).
  type=(-DCMAKE_BUILD_TYPE=Debug "-DCMAKE_CXX_FLAGS_DEBUG=-O1 -Wno-uninitialized" -DCMAKE_C_FLAGS_DEBUG=-O1)
  targets=(flowstep flowstep_reader_tests)
else
  type=(-DCMAKE_BUILD_TYPE=RelWithDebInfo)
  targets=(flowstep_tests)
fi
cmake -S . -B "$build" "${type[@]}" -DFLOWSTEP_BUILD_VIEWER=OFF -DFLOWSTEP_BUILD_TRAINER=OFF \
  -DFLOWSTEP_BUILD_BENCH=OFF -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_C_FLAGS="$flags" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" > /dev/null
nice cmake --build "$build" --target "${targets[@]}" -j"$(nproc)"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0" UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
if ((readers)); then
  start=$(date +%s)
  "$build/flowstep_reader_tests"
  echo "sanitize: the readers' and the command line's tests passed under ASan and UBSan in $(($(date +%s) - start)) s"
else
  nice ctest --test-dir "$build" -j"$(nproc)" --output-on-failure ${2:+-R "$2"}
fi
