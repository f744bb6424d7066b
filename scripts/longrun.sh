#!/usr/bin/env bash
# The long-run check (not a timed test): an hour of generation (72,000 frames at 20 fps) from each
# bundled model with the legs, then 30 % of the markers, knocked out of the history must stay finite
# (every coordinate of every frame) with memory flat: the peak RSS of the hour may exceed that
# of six minutes (7,200 frames) only by what the longer output itself takes (its arrays, held about
# four times over while the archive is written), plus 16 MB.
#   scripts/longrun.sh [build dir (build)]
set -euo pipefail
cd "$(dirname "$0")/.."
exe="${1:-build}/flowstep"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT

# Peak RSS in kB of one generate run; its output in $out/gen.npz.
peak_kb() {
  /usr/bin/time -f "%M" -o "$out/rss" "$exe" generate --model "$1" --missing "$2" --frames "$3" --constant 1.3,0,10 --allow-divergence \
    --seed 7 -o "$out/gen.npz" 2> "$out/log" || { cat "$out/log"; return 1; }
  cat "$out/rss"
}

# Exit 0 when the archive's markers are all finite (python3's zipfile and array: no numpy needed).
# A diverged sequence (a bone past the generator's length limit, generator.h) is reported, not
# failed: it keeps its last good pose, and MG losing its legs is the paper's point.
check_finite() {
  python3 - "$1" <<'PY'
import array, math, struct, sys, zipfile
z = zipfile.ZipFile(sys.argv[1])
def data(name):
    raw = z.read(name + ".npy")
    length = struct.unpack("<H", raw[8:10])[0]
    return raw[10 + length:]
diverged = struct.unpack("<q", data("diverged_frame"))[0]
markers = array.array("f"); markers.frombytes(data("markers"))
bad = sum(1 for v in markers if not math.isfinite(v))
state = "no divergence" if diverged < 0 else f"diverged at frame {diverged}"
print(f"{len(markers) // 63} frames, {state}, {bad} non-finite values")
sys.exit(0 if bad == 0 else 1)
PY
}

status=0
for model in assets/models/mg.safetensors assets/models/stmg.safetensors; do
  for missing in legs random:0.3; do
    short=$(peak_kb "$model" "$missing" 7200)
    start=$(date +%s.%N)
    long=$(peak_kb "$model" "$missing" 72000)
    seconds=$(echo "$(date +%s.%N) - $start" | bc)
    allowed=$((short + 4 * (72000 - 7200) * 67 * 4 / 1024 + 16384))
    verdict=ok
    check_finite "$out/gen.npz" > "$out/finite" || verdict="NOT FINITE"
    ((long <= allowed)) || verdict="MEMORY GREW"
    [[ $verdict == ok ]] || status=1
    printf "longrun: %-22s %-10s 72000 frames in %5.1f s, peak %4d MB (7200 frames: %4d MB, allowed %4d MB); %s: %s\n" \
      "$(basename "$model")" "$missing" "$seconds" $((long / 1024)) $((short / 1024)) $((allowed / 1024)) \
      "$(cat "$out/finite")" "$verdict"
  done
done
exit $status
