#!/usr/bin/env bash
# The main job on the built-in sample: install, build, make the sample, compress it (raw stream
# and mesh-cache glTF), decode it, and report size, ratio and RMS.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j2
out=build/sample
rm -rf "$out"
build/hdmc sample "$out/frames"
build/hdmc encode "$out/frames" "$out/sample.hdmc"
build/hdmc decode "$out/sample.hdmc" "$out/decoded"
build/hdmc eval "$out/frames" "$out/sample.hdmc"
build/hdmc convert "$out/frames" "$out/sample.glb"
