#!/usr/bin/env bash
# Installs everything hdmc builds and tests with, from Debian 12 packages (run as root).
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
packages=(
  cmake g++ make pkg-config git xz-utils ca-certificates time
  libtinygltf-dev nlohmann-json3-dev libstb-dev libdraco-dev draco libmeshoptimizer-dev doctest-dev
  libglfw3-dev libglm-dev libimgui-dev libepoxy-dev
  xvfb xauth libgl1-mesa-dri
  clang libclang-rt-14-dev
  emscripten chromium
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
command -v npm >/dev/null || missing+=(nodejs npm)
if [ ${#missing[@]} -gt 0 ]; then
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
