#!/usr/bin/env bash
# Browser vs native decode time for the same EXT_hdmc_morph_compression streams (for docs/RESULTS.md):
#   web/bench/run.sh [REPEAT]
# Needs web/dist (web/build.sh), npm packages (npm ci in web/) and an hdmc CLI (HDMC_CLI, or
# build/hdmc). Inputs: the built-in sample as a mesh cache (always), and from ../shared/data when
# present Horse/flamingo/RobotExpressive (hdmc encode) and the horse-gallop sequence (hdmc convert).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
web="$(dirname "$here")"
root="$(dirname "$web")"
repeat="${1:-20}"
cli="${HDMC_CLI:-$root/build/hdmc}"
shared="$root/../shared/data"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT

# The native reference: the same lib/*.cpp with the flags of the CMake RelWithDebInfo build.
cc -O2 -DNDEBUG -ffp-contract=off -I"$root/lib" -c "$here/native_decode.c" -o "$out/native_decode.o"
c++ -std=c++17 -O2 -DNDEBUG -ffp-contract=off -I"$root/lib" "$out/native_decode.o" "$root"/lib/*.cpp \
  -o "$out/native_decode"

files=()
"$cli" sample "$out/sample" >/dev/null 2>&1
"$cli" convert "$out/sample" "$out/sample-120x3074.glb" >/dev/null 2>&1
files+=("$out/sample-120x3074.glb")
for f in Horse flamingo RobotExpressive; do
  if [[ -f "$shared/gltf/$f.glb" ]]; then
    "$cli" encode "$shared/gltf/$f.glb" "$out/$f.glb" >/dev/null 2>&1
    files+=("$out/$f.glb")
  fi
done
if [[ -f "$shared/sequences/horse-gallop.tar.xz" ]]; then
  mkdir -p "$out/hg" && tar -xJf "$shared/sequences/horse-gallop.tar.xz" -C "$out/hg"
  dir="$(dirname "$(find "$out/hg" -name '*.obj' | head -1)")"
  "$cli" convert "$dir" "$out/horse-gallop.glb" >/dev/null 2>&1
  files+=("$out/horse-gallop.glb")
fi
echo "CPU: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'); chromium $(/usr/bin/chromium --version 2>/dev/null | awk '{print $2}'); repeat $repeat"
cd "$web" && node bench/bench.mjs "$out/native_decode" "$repeat" "${files[@]}"
