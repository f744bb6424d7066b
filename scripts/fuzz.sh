#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz with clang, AddressSanitizer and UBSan (only the readers'
# folders of flow/, not the whole project) and runs each for a bounded time from a seed corpus made of the test
# fixtures and flowstep's own writers. The regression inputs in tests/fixtures/fuzz/<target>/ (crashes
# found earlier) and tests/fixtures/hostile/ (the inputs that walked around a budget) run first. A crash, leak, timeout or out-of-memory fails the script, leaving its input
# in BUILD/crash-<target>-*.  (scripts/test.sh runs this when clang++ is installed.)
#   scripts/fuzz.sh [seconds per target (20)] [build dir (build-fuzz)]
set -euo pipefail
shopt -s nullglob
cd "$(dirname "$0")/.."
seconds="${1:-20}"
build="${2:-build-fuzz}"
if ! command -v clang++ > /dev/null; then
  echo "fuzz: clang++ not found, fuzz targets skipped"
  exit 0
fi
CC=clang CXX=clang++ cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFLOWSTEP_FUZZ=ON \
  -DFLOWSTEP_BUILD_VIEWER=OFF -DFLOWSTEP_BUILD_TRAINER=OFF -DFLOWSTEP_BUILD_BENCH=OFF > /dev/null
cmake --build "$build" --target fuzzers -j"$(nproc)"

corpus="$build/corpus"
rm -rf "$corpus"
mkdir -p "$corpus/bvh"
cp tests/fixtures/*.bvh "$corpus/bvh/"
"$build/tests/fuzz/fuzz_make_seeds" "$corpus"

export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1}" UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1}"
status=0
for target in bvh npz safetensors csv; do
  fuzzer="$build/tests/fuzz/fuzz_$target"
  log="$build/fuzz-$target.log"
  regressions=(tests/fixtures/fuzz/"$target"/* tests/fixtures/hostile/*."$target")
  if ((${#regressions[@]} > 0)) && ! "$fuzzer" -malloc_limit_mb=200 "${regressions[@]}" > "$log" 2>&1; then
    tail -n 40 "$log"
    echo "fuzz: $target: a regression input fails again"
    status=1
    continue
  fi
  # 2 GB and 10 s per input: half what the campaign allowed; the readers' limits keep every input
  # far below both, so hitting either is a finding. No one allocation may pass the refusal budget
  # (flow/io/limits.h kRefusalMemoryBytes, 200 MB): a budget that is walked around is a finding too.
  if ! "$fuzzer" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=200 -print_final_stats=1 \
      -artifact_prefix="$build/crash-$target-" "$corpus/$target" > "$log" 2>&1; then
    tail -n 40 "$log"
    echo "fuzz: $target: FAILED, the input is in $build/crash-$target-*"
    status=1
    continue
  fi
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
  rss=$(sed -n 's/^stat::peak_rss_mb: *//p' "$log")
  echo "fuzz: $target: ${runs} inputs in ${seconds} s, peak ${rss} MB, ${#regressions[@]} regression inputs, no finding"
done
exit $status
