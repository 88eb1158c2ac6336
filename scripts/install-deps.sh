#!/usr/bin/env bash
# Installs the Debian 12 packages EEMC needs, only when some are missing.
#   scripts/install-deps.sh          build + demo packages
#   scripts/install-deps.sh test     also what the test suite needs (clang for fuzzing, libc++ for the libc++
#                                    build, XGBoost, scikit-learn)
set -euo pipefail

packages=(cmake make g++ git ca-certificates libeigen3-dev libglm-dev nlohmann-json3-dev catch2 libbenchmark-dev libbullet-dev)
# eemc render and the viewer's screenshots write PNGs (zlib); the viewer: GLFW, OpenGL, Dear ImGui.
packages+=(zlib1g-dev pkg-config libglfw3-dev libgl-dev libgl1-mesa-dev libimgui-dev)
if [[ "${1:-}" == "test" || "${1:-}" == "all" ]]; then
  # clang-format-14: the CTest clang_format checks the layout with the version that wrote it.
  packages+=(clang clang-format-14 libclang-rt-14-dev libc++-dev libc++abi-dev libxgboost-dev python3 python3-numpy python3-xgboost python3-sklearn)
  # The viewer's headless screenshot test: a virtual X display and Mesa's software OpenGL.
  packages+=(xvfb xauth libgl1-mesa-dri)
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[[ ${#missing[@]} -eq 0 ]] && exit 0

echo "eemc: installing missing Debian packages: ${missing[*]}"
sudo=""
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "eemc: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
  sudo="sudo"
fi
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
