#!/usr/bin/env bash
# Sizes of the shared glTF assets and sequences before/after hdmc, and the I-frame comparison
# with Draco; rewrites the gltf section of docs/RESULTS.md.
# usage: tools/gltf_experiment.sh   (after building; needs ../shared/data)
set -euo pipefail
cd "$(dirname "$0")/.."
hdmc=${HDMC:-build/hdmc}
shared=${HDMC_SHARED_DIR:-../shared}
work=build/gltf-experiment
mkdir -p "$work" docs/results/iframe
for a in Horse flamingo RobotExpressive; do
  "$hdmc" encode "$shared/data/gltf/$a.glb" "$work/$a.glb" --raw-base --mode paper --json >"$work/$a.json"
  "$hdmc" encode "$shared/data/gltf/$a.glb" "$work/$a-draco.glb" --mode paper --json >"$work/$a-draco.json"
  "$hdmc" compare-iframe "$shared/data/gltf/$a.glb" --json --svg "docs/results/iframe/$a.svg" >"$work/$a-iframe.json"
done
for s in chickenCrossing pcow horse-gallop; do
  [ -d "$work/$s" ] || tar xJf "$shared/data/sequences/$s.tar.xz" -C "$work"
  "$hdmc" convert "$work/$s" "$work/$s-plain.glb" --no-compress --json >"$work/$s-plain.json"
  "$hdmc" convert "$work/$s" "$work/$s.glb" --raw-base --mode paper --json >"$work/$s.json"
  "$hdmc" convert "$work/$s" "$work/$s-draco.glb" --mode paper --json >"$work/$s-draco.json"
  "$hdmc" compare-iframe "$work/$s" --json --svg "docs/results/iframe/$s.svg" >"$work/$s-iframe.json"
done
python3 tools/gltf_md.py "$work" docs/RESULTS.md
