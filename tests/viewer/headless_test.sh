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
# in IPP it changes frame 20 too; a dropped frame out of range exits 1. Files with NORMAL
# targets get the normal-angle heat map (degrees) against their original; others do not.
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

# Stored streams play as stored: a .hdmc written by `hdmc encode` (also without its extension)
# and a compressed glTF written by `hdmc convert` show the file's own bytes and step; RMS is
# unavailable without --original and measured with it; a given --step re-encodes.
HDMC=$BUILD/hdmc
json_field() { # FILE python-expression-on-j
    python3 -c "import json,sys; j=json.load(open(sys.argv[1])); print($2)" "$1"
}
if [ -x "$HDMC" ]; then
    "$HDMC" sample "$OUT/seq" --frames 30 >/dev/null 2>&1
    "$HDMC" encode "$OUT/seq" "$OUT/s.hdmc" --step 0.004 --structure ltr >/dev/null 2>&1
    cp "$OUT/s.hdmc" "$OUT/s_noext"
    "$HDMC" convert "$OUT/seq" "$OUT/s.glb" --step 0.004 >/dev/null 2>&1
    size=$(wc -c <"$OUT/s.hdmc" | tr -d ' ')
    stream_is() { # JSON stored measured bytes-or-"" step-or-""
        [ "$(json_field "$1" 'j["stream"]["stored"]')" = "$2" ] &&
            [ "$(json_field "$1" 'j["stream"]["measured"]')" = "$3" ] &&
            { [ -z "$4" ] || [ "$(json_field "$1" 'j["stream"]["bytes"]')" = "$4" ]; } &&
            { [ -z "$5" ] || [ "$(json_field "$1" 'round(j["stream"]["step"], 9)')" = "$5" ]; }
    }
    view_json() { # OUT.json, arguments
        json=$1
        shift
        "$VIEW" "$@" --frames 3 --json --size 1280x800 >"$json"
    }
    check ".hdmc opens" view_json "$OUT/h.json" "$OUT/s.hdmc"
    check "... plays as stored: its bytes and step, no RMS without an original" \
        stream_is "$OUT/h.json" True False "$size" 0.004
    check "... the 'RMS unavailable' line and the plots inside the panel" \
        "$HERE/layout_check.py" "$OUT/h.json" --items readout_rms,plot_bits --no-scroll
    check ".hdmc without its extension opens as the same stream" view_json "$OUT/h2.json" \
        "$OUT/s_noext"
    check "... as stored" stream_is "$OUT/h2.json" True False "$size" 0.004
    check ".hdmc with --original" view_json "$OUT/h3.json" "$OUT/s.hdmc" --original "$OUT/seq"
    check "... is measured against the original" stream_is "$OUT/h3.json" True True "$size" 0.004
    check ".hdmc with --step re-encodes" view_json "$OUT/h4.json" "$OUT/s.hdmc" --step 0.01
    check "... from the file's decoding, measured against it" stream_is "$OUT/h4.json" False True \
        "" 0.01
    check "compressed glTF opens" view_json "$OUT/g.json" "$OUT/s.glb"
    check "... plays its stored stream (step 0.004)" stream_is "$OUT/g.json" True False "" 0.004
    # NORMAL targets (hdmc convert --with-normals): a second heat map, the angle of the decoded
    # normals in degrees, against the original's (--original FILE.glb, or what the viewer
    # re-encodes from), none without a reference, none for a file without NORMAL targets.
    "$HDMC" convert "$OUT/seq" "$OUT/n_plain.glb" --no-compress --with-normals >/dev/null 2>&1
    "$HDMC" convert "$OUT/seq" "$OUT/n.glb" --step 0.004 --with-normals >/dev/null 2>&1
    normals_are() { # JSON measured [reference [exact]]: the normal-angle heat map's figures
        python3 - "$@" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
n, h, measured = j["normals"], j["heatmap"], sys.argv[2] == "True"
ok = n is not None and n["measured"] == measured and n["stream_bytes"] > 0
ok = ok and h["kind"] == "normal_angle" and h["shown"] == measured
if measured and len(sys.argv) > 4:  # re-encoded at the file's own step: given back exactly
    ok = ok and n["reference"] == sys.argv[3] and n["max_degrees"] == 0
elif measured:
    ok = ok and n["reference"] == sys.argv[3] and h["scale"] == 5
    ok = ok and 0 < n["mean_degrees"] <= n["max_degrees"] < 5 and 0 < n["frame_max_degrees"]
print(n, h) if not ok else None
sys.exit(0 if ok else 1)
PY
    }
    check "glTF with a NORMAL stream, --original the plain file, --normal-heatmap" view_json \
        "$OUT/n1.json" "$OUT/n.glb" --original "$OUT/n_plain.glb" --normal-heatmap --heatmap
    check "... the angle against the original, degrees > 0" normals_are "$OUT/n1.json" True original
    check "... the heat-map choice and the angle readout inside the panels" \
        "$HERE/layout_check.py" "$OUT/n1.json" --items heat_kind,readout_normals,plot_normals --no-scroll
    check "plain glTF with NORMAL targets (normals re-encoded here)" view_json "$OUT/n2.json" \
        "$OUT/n_plain.glb" --normal-heatmap
    check "... the angle against the original" normals_are "$OUT/n2.json" True original
    check "compressed glTF without an original" view_json "$OUT/n3.json" "$OUT/n.glb" \
        --normal-heatmap
    check "... plays its NORMAL stream, no angle to show" normals_are "$OUT/n3.json" False
    check "compressed glTF, --step re-encodes" view_json "$OUT/n4.json" "$OUT/n.glb" \
        --normal-heatmap --step 0.01
    check "... its normals at the file's normal step: 0 degrees from the file's decoding" \
        normals_are "$OUT/n4.json" True "file's decoding" exact
    check "compressed glTF, --normal-step 1/32 re-encodes" view_json "$OUT/n6.json" "$OUT/n.glb" \
        --normal-heatmap --normal-step 0.03125
    check "... the angle against the file's decoding, degrees > 0" normals_are "$OUT/n6.json" \
        True "file's decoding"
    check "a glTF without NORMAL targets" view_json "$OUT/n5.json" "$OUT/s.glb" --normal-heatmap
    check "... has no normal-angle heat map" python3 -c "
import json, sys; j = json.load(open(sys.argv[1]))
sys.exit(0 if j['normals'] is None and j['heatmap']['kind'] == 'vertex_error' else 1)" \
        "$OUT/n5.json"
    nshot() { "$VIEW" "$OUT/n.glb" --original "$OUT/n_plain.glb" --size 640x480 --no-ui --frame 12 "$@"; }
    check "normal-angle heat map renders" nshot --normal-heatmap --screenshot "$OUT/n_normal.png"
    check "vertex-error heat map of the same frame renders" nshot --heatmap \
        --screenshot "$OUT/n_vertex.png"
    check "... the two heat maps differ" "$CMP" "$OUT/n_normal.png" "$OUT/n_vertex.png"
    check "normal-angle heat map at scale 0.5 degrees" nshot --normal-heatmap --heat-scale 0.5 \
        --screenshot "$OUT/n_normal_fine.png"
    check "... the scale changes it" "$CMP" "$OUT/n_normal.png" "$OUT/n_normal_fine.png"
    "$HDMC" sample "$OUT/seq20" --frames 20 >/dev/null 2>&1
    check "an original that does not match exits 1 with a message" expect_error \
        "the stream has 30 frames x .*, but --original seq20 has 20 x" "$OUT/s.hdmc" \
        --original "$OUT/seq20"
else
    echo "skip: stored streams ($HDMC not built)"
fi
echo "just text" >"$OUT/text.glb"
check "a text file renamed .glb exits 1 with one line" expect_error "not a glTF file" "$OUT/text.glb"
check "... and only one line" test "$(wc -l <"$OUT/stderr.txt")" -eq 1
bench_refuses() {
    set +e
    "$VIEW" --sample --bench --step 1e9 >/dev/null 2>"$OUT/bench.txt"
    code=$?
    set -e
    [ "$code" -ne 0 ] && grep -q "too large for this data" "$OUT/bench.txt"
}
check "--bench --step 1e9 is refused with the step range" bench_refuses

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
