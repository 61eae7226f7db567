#!/bin/sh
# Regenerates the viewer screenshots of the README (docs/viewer/*.png) in one command:
#
#   tools/viewer_screenshots.sh [BUILD_DIR] [OUT_DIR]     (defaults: build, docs/viewer)
#
# Needs hdmc-view and hdmc in BUILD_DIR, xvfb-run (or a display), and the real sequences of
# ../shared/data/sequences (chickenCrossing, horse-gallop), unpacked into a temporary folder.
# launch.png comes from the interactive window itself (--frames: the real event loop, the input
# loading after the first frames), the others from headless renders of the same UI.
set -eu

ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${1:-$ROOT/build}
OUT=${2:-$ROOT/docs/viewer}
DATA=${HDMC_DATA:-$ROOT/../shared/data}
VIEW=$BUILD/hdmc-view
for f in "$VIEW" "$DATA/sequences/chickenCrossing.tar.xz" "$DATA/sequences/horse-gallop.tar.xz"; do
    if [ ! -e "$f" ]; then
        echo "viewer_screenshots: $f not found" >&2
        exit 1
    fi
done
if [ -z "${DISPLAY:-}" ]; then
    exec xvfb-run -a -s "-screen 0 1600x1000x24" "$0" "$@"
fi

TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT INT TERM
for s in chickenCrossing horse-gallop; do
    tar -xJf "$DATA/sequences/$s.tar.xz" -C "$TMP"
done
mkdir -p "$OUT"
CHICKEN=$TMP/chickenCrossing
HORSE=$TMP/horse-gallop

shot() { # name, arguments
    name=$1
    shift
    echo "$name.png: hdmc-view $*"
    "$VIEW" "$@" --screenshot "$OUT/$name.png"
}

# At launch: the interactive window 10 frames after chickenCrossing has loaded, whole panels.
shot launch "$CHICKEN" --size 1600x900 --frames 10 >/dev/null
# Mid-walk, the camera following the chicken's centre (by default it shows the whole path).
shot walk "$CHICKEN" --size 1600x900 --frame 200 --follow
# The error heat map on the default scale, (0.5 + deadzone) x step, at a coarse step.
shot heatmap "$HORSE" --size 1600x900 --frame 20 --heatmap --step 0.01
# A simulated loss of frames 10 and 60 in an LTR stream: the damage ends at the next LTR frame.
shot loss --sample --size 1600x900 --structure ltr --frame 13 --heatmap --heat-scale 0.04 \
    --drop-frames 10,60
shot wireframe --sample --frame 30 --wireframe --no-ui --size 960x600
shot side_by_side "$CHICKEN" --frame 200 --view side-by-side --heatmap --step 0.01 --follow \
    --no-ui --size 1200x600
