#!/usr/bin/env bash
# Installs the Debian 12 packages morphotex builds, tests and runs with
# (only those missing), then configures and builds into build/: every target,
# or only the targets named as arguments (the demo builds `morphotex` alone).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"

packages=(
  build-essential cmake ninja-build pkg-config python3
  libeigen3-dev libopenmesh-dev libstb-dev libsuitesparse-dev libopenblas-dev
  nlohmann-json3-dev libcli11-dev libgtest-dev libbenchmark-dev
  libglfw3-dev libglm-dev libepoxy-dev libimgui-dev libtinygltf-dev
  xvfb xauth xdotool libgl1-mesa-dri libx11-dev
  clang libclang-rt-14-dev libcgal-dev libboost-dev
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  sudo_cmd=()
  [[ $(id -u) -ne 0 ]] && sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

cmake -S "$root" -B "$root/build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
targets=()
for t in "$@"; do targets+=(--target "$t"); done
cmake --build "$root/build" --parallel "$(nproc)" "${targets[@]}"
