#!/usr/bin/env bash
# Time to first frame (issue 12, item 5): hdmc against gltfpack -cc at equal position RMS, in
# headless chromium under throttled networks. Builds the inputs, runs the page, prints markdown.
#   web/bench/ttff/run.sh [--reps N] [--gzip on|off|both] [--mbits 5,50] [--latency MS] [--reuse]
#   --reuse: keep WORK/files from the last run (skips prepare.mjs, about 3 minutes)
# env: HDMC        the CLI (default build/hdmc)
#      WORK        scratch folder (default ${TMPDIR:-/tmp}/hdmc-ttff; inputs are rebuilt each run)
#      SEQ_DIR     folder with the unpacked sequences pcow/, horse-gallop/, chickenCrossing/
#                  (default: unpacked from ../shared/data/sequences into WORK/seq)
#      SHARED_GLTF the real assets (default ../shared/data/gltf; skipped when absent)
#      DIST        the built web/dist (default web/dist; copied into WORK first, so a rebuild
#                  by someone else mid-run changes nothing)
# Needs npm ci in web/ (playwright-core, three, gltfpack, glTF Transform) and /usr/bin/chromium.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
web=$(cd "$here/../.." && pwd)
root=$(cd "$web/.." && pwd)
reps=3 gzip=both mbits=5,50 latency=20 reuse=0
while [ $# -gt 0 ]; do
  case "$1" in
    --reps) reps=$2; shift 2 ;;
    --gzip) gzip=$2; shift 2 ;;
    --mbits) mbits=$2; shift 2 ;;
    --latency) latency=$2; shift 2 ;;
    --reuse) reuse=1; shift ;;
    *) echo "run.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
HDMC=$(realpath "${HDMC:-$root/build/hdmc}")
WORK=${WORK:-${TMPDIR:-/tmp}/hdmc-ttff}
DIST=${DIST:-$web/dist}
SHARED_GLTF=${SHARED_GLTF:-$root/../shared/data/gltf}
[ -x "$HDMC" ] || { echo "run.sh: $HDMC not found (build hdmc_tool or set HDMC)" >&2; exit 1; }
[ -f "$DIST/hdmc-three.mjs" ] || { echo "run.sh: $DIST has no hdmc-three.mjs (web/build.sh)" >&2; exit 1; }
[ -d "$web/node_modules/playwright-core" ] || { echo "run.sh: npm ci in web/ first" >&2; exit 1; }
mkdir -p "$WORK"
WORK=$(realpath "$WORK")
rm -rf "$WORK/dist"
[ "$reuse" = 1 ] && [ -f "$WORK/files/manifest.json" ] || { reuse=0; rm -rf "$WORK/files"; }
cp -r "$DIST" "$WORK/dist"

if [ -z "${SEQ_DIR:-}" ]; then
  SEQ_DIR=$WORK/seq
  for s in pcow horse-gallop chickenCrossing; do
    a=$root/../shared/data/sequences/$s.tar.xz
    if [ ! -d "$SEQ_DIR/$s" ] && [ -f "$a" ]; then mkdir -p "$SEQ_DIR" && tar xJf "$a" -C "$SEQ_DIR"; fi
  done
fi
synth=$WORK/synthetic-40k
[ -d "$synth" ] || python3 "$root/tools/peers/synth.py" --vertices 40000 --frames 60 --seed 1 --shuffle 0.02 "$synth" >/dev/null

inputs=()
for s in pcow horse-gallop chickenCrossing; do
  [ -d "$SEQ_DIR/$s" ] && inputs+=(--seq "$s=$SEQ_DIR/$s") || echo "run.sh: no $SEQ_DIR/$s, skipped" >&2
done
inputs+=(--seq "synthetic-40k=$synth")
for g in Horse flamingo RobotExpressive; do
  [ -f "$SHARED_GLTF/$g.glb" ] && inputs+=(--glb "$g=$SHARED_GLTF/$g.glb") || echo "run.sh: no $SHARED_GLTF/$g.glb, skipped" >&2
done

cd "$web"
[ "$reuse" = 1 ] || node "$here/prepare.mjs" --hdmc "$HDMC" --work "$WORK/files" "${inputs[@]}" >&2
case "$gzip" in both) modes="on off" ;; on|off) modes=$gzip ;; *) echo "run.sh: --gzip on|off|both" >&2; exit 2 ;; esac
echo "hdmc $HDMC (tree at $(git -C "$root" rev-parse --short HEAD)), $(/usr/bin/chromium --version 2>/dev/null), three $(node -p 'JSON.parse(fs.readFileSync("node_modules/three/package.json")).version'), gltfpack $(node -p 'JSON.parse(fs.readFileSync("node_modules/gltfpack/package.json")).version')"
for m in $modes; do
  echo
  node "$here/ttff.mjs" --manifest "$WORK/files/manifest.json" --dist "$WORK/dist" --reps "$reps" --mbits "$mbits" \
    --latency "$latency" --gzip "$m" --out "$WORK/results-gzip-$m.json"
done
