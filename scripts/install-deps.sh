#!/usr/bin/env bash
# Installs the Debian packages flowstep builds and tests with. Idempotent: skips what is present.
#   scripts/install-deps.sh            everything (the viewer, the tests, the trainer)
#   scripts/install-deps.sh --no-torch everything but libtorch (the trainer is then not built)
set -euo pipefail

packages=(
  build-essential cmake pkg-config git
  libeigen3-dev nlohmann-json3-dev libcli11-dev libzip-dev zipcmp zipmerge ziptool
  libtinygltf-dev           # glTF / GLB export (flow/exchange/gltf_export.cpp)
  libglfw3-dev libimgui-dev libglm-dev libstb-dev python3-glad
  libgl1-mesa-dri xvfb xauth
  catch2 libbenchmark-dev
  ffmpeg assimp-utils   # video from the viewer (--video, the Export panel); a real BVH client in the tests
  clang libclang-rt-14-dev  # libFuzzer and the sanitizers' runtimes (scripts/fuzz.sh)
  clang-format ccache       # the format check (scripts/check-format.sh); faster rebuilds
)
[[ "${1:-}" == "--no-torch" ]] || packages+=(libtorch-dev libopenblas0-openmp)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

sudo=""
[[ $(id -u) == 0 ]] || sudo="sudo"
echo "install-deps: installing ${missing[*]}"
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
