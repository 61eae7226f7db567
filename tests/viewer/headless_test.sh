#!/bin/sh
# Headless test of hdmc-view: renders the built-in sample with --screenshot and checks the
# images with hdmc-png-compare (built beside hdmc-view).
#
#   tests/viewer/headless_test.sh [BUILD_DIR]     (default: build)
#
# Without a display it re-runs itself under xvfb-run (Mesa's software OpenGL is enough).
# Checks: two different frames give non-blank images that differ; the heat map changes when
# the step changes (same colour scale); the full UI renders; an input that cannot be opened and
# a frame out of range exit 1 with a message on stderr and write no file. Loss simulation: in an
# LTR stream (period 8: LTR frames 0, 8, 16, ...) dropping frame 10 changes the heat map of
# frame 13 (drifted) and leaves frames 16 and 20 (at and after the next LTR frame) unchanged;
# in IPP it changes frame 20 too; a dropped frame out of range exits 1.
# Interactive path: --frames N runs the real event loop in a visible window (the input loads
# after the first frames, as for a user) and --json prints where the panels and their items
# were on the last frame; layout_check.py asserts that the readout, the plots, the loss lines
# and the key list lie inside their panels and the panels inside the window, that nothing
# scrolls in a window large enough, and that the panel scrolls (and stays inside) in a small one.
set -eu

BUILD=${1:-build}
VIEW=$BUILD/hdmc-view
CMP=$BUILD/hdmc-png-compare
for tool in "$VIEW" "$CMP"; do
    if [ ! -x "$tool" ]; then
        echo "headless_test: $tool not found (build the hdmc-view target first)" >&2
        exit 1
    fi
done

if [ -z "${DISPLAY:-}" ]; then
    if [ -n "${HDMC_VIEW_TEST_XVFB:-}" ]; then
        echo "headless_test: xvfb-run gave no DISPLAY" >&2
        exit 1
    fi
    if ! command -v xvfb-run >/dev/null 2>&1; then
        echo "headless_test: no DISPLAY and no xvfb-run (apt install xvfb xauth libgl1-mesa-dri)" >&2
        exit 1
    fi
    HDMC_VIEW_TEST_XVFB=1 exec xvfb-run -a -s "-screen 0 1280x1024x24" "$0" "$@"
fi

OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT INT TERM
failures=0
check() { # description, command...
    what=$1
    shift
    if "$@"; then
        echo "ok: $what"
    else
        echo "FAILED: $what" >&2
        failures=$((failures + 1))
    fi
}
shot() { "$VIEW" --sample --size 640x480 "$@"; }
same() { # A.png B.png: both not blank and no pixel differs by more than 8 levels
    "$CMP" "$1" && "$CMP" "$2" && ! "$CMP" "$1" "$2" --min-diff 0.000001
}
expect_error() { # stderr pattern, arguments...
    pattern=$1
    shift
    set +e
    "$VIEW" "$@" --screenshot "$OUT/never.png" 2>"$OUT/stderr.txt"
    code=$?
    set -e
    [ "$code" -eq 1 ] && grep -q "$pattern" "$OUT/stderr.txt" && [ ! -e "$OUT/never.png" ]
}

check "render frame 0" shot --no-ui --frame 0 --screenshot "$OUT/frame0.png"
check "render frame 40" shot --no-ui --frame 40 --screenshot "$OUT/frame40.png"
check "frames 0 and 40 are not blank and differ" "$CMP" "$OUT/frame0.png" "$OUT/frame40.png"

check "heat map at step 0.001" shot --no-ui --frame 40 --heatmap --heat-scale 0.01 --step 0.001 \
    --screenshot "$OUT/heat_fine.png"
check "heat map at step 0.01" shot --no-ui --frame 40 --heatmap --heat-scale 0.01 --step 0.01 \
    --screenshot "$OUT/heat_coarse.png"
check "the heat map changes with the step" "$CMP" "$OUT/heat_fine.png" "$OUT/heat_coarse.png"

check "full UI, wireframe, side by side" shot --frame 5 --wireframe --view side-by-side \
    --screenshot "$OUT/ui.png"
check "the UI image is not blank" "$CMP" "$OUT/ui.png"

# Loss simulation (same colour scale everywhere).
loss() { shot --no-ui --heatmap --heat-scale 0.01 "$@"; }
for f in 13 16 20; do
    check "ltr frame $f, no loss" loss --structure ltr --frame $f --screenshot "$OUT/ltr$f.png"
    check "ltr frame $f, frame 10 dropped" loss --structure ltr --frame $f --drop-frames 10 \
        --screenshot "$OUT/ltr${f}_drop.png"
done
check "a dropped frame changes a later frame before the next LTR frame" \
    "$CMP" "$OUT/ltr13.png" "$OUT/ltr13_drop.png"
check "... and not the next LTR frame" same "$OUT/ltr16.png" "$OUT/ltr16_drop.png"
check "... nor a frame after it" same "$OUT/ltr20.png" "$OUT/ltr20_drop.png"
check "extrapolating concealment renders" loss --structure ltr --frame 13 --drop-frames 10 \
    --conceal extrapolate --screenshot "$OUT/ltr13_extra.png"
check "the concealment mode matters" "$CMP" "$OUT/ltr13_drop.png" "$OUT/ltr13_extra.png"
check "ipp frame 20, no loss" loss --frame 20 --screenshot "$OUT/ipp20.png"
check "ipp frame 20, frame 10 dropped" loss --frame 20 --drop-frames 10 --screenshot "$OUT/ipp20_drop.png"
check "in ipp the damage reaches frame 20" "$CMP" "$OUT/ipp20.png" "$OUT/ipp20_drop.png"
check "full UI with a loss (plot, status strip)" shot --structure ltr --frame 13 --heatmap \
    --drop-frames 10,40-41 --screenshot "$OUT/loss_ui.png"
check "the loss UI image is not blank" "$CMP" "$OUT/loss_ui.png"

# The interactive window, as a user meets it.
HERE=$(dirname "$0")
interactive() { # OUT.json OUT.png, then arguments
    json=$1
    png=$2
    shift 2
    "$VIEW" --sample --frames 5 --json --screenshot "$png" "$@" >"$json"
}
ALL_ITEMS=use_ltr,loss_damaged,keys,readout_rms,plot_bits,plot_rms
check "interactive launch, 1280x800, with a loss" interactive "$OUT/launch.json" "$OUT/launch.png" \
    --size 1280x800 --drop-frames 10
check "... the window's image is not blank" "$CMP" "$OUT/launch.png"
check "... every control inside its panel, panels inside the window, no scrolling" \
    "$HERE/layout_check.py" "$OUT/launch.json" --items "$ALL_ITEMS" --no-scroll
check "interactive launch, 1280x480 (too small for the panel)" interactive "$OUT/small.json" \
    "$OUT/small.png" --size 1280x480 --drop-frames 10
check "... the panels stay inside the window and the controls scroll" \
    "$HERE/layout_check.py" "$OUT/small.json" --items readout_rms --scrolls controls

check "a missing input exits 1 with a message" expect_error "no such file" "$OUT/missing"
mkdir "$OUT/empty"
check "a folder without OBJ files exits 1 with a message" expect_error "no .obj files" "$OUT/empty"
check "a frame out of range exits 1 with a message" expect_error "frames 0\.\.119" --sample --frame 120
check "a dropped frame out of range exits 1 with a message" expect_error "drop-frames 120, .*frames 0\.\.119" \
    --sample --drop-frames 5,120

if [ "$failures" -ne 0 ]; then
    echo "headless_test: $failures check(s) failed" >&2
    exit 1
fi
echo "headless_test: all checks passed"
