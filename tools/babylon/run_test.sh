#!/bin/sh
# ctest babylon: what a Babylon.js user gets from hdmc's mesh caches, checked in Node (NullEngine)
# with tools/babylon/check.mjs on files made from the built-in sample (no shared data needed):
#   the compressed file (extension required: Babylon must refuse it, it has no decoder for it),
#   its `hdmc decode` output (plain targets, sparse weights output),
#   `hdmc convert --fallback` (extension used only, Draco base) and --fallback --raw-base,
#   the decoded file with every target naming one accessor (accessor sharing, spec item 4).
# Then negative controls: a reference frame off by 1e-3 in one coordinate, and weights that are
# no longer one-hot, must each make the check fail.
# usage: tools/babylon/run_test.sh [path/to/hdmc]   (default: build/hdmc)
# Needs: node and tools/babylon/node_modules (npm ci --prefix tools/babylon; tools/test.sh runs it).
set -eu
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
HDMC=${1:-$ROOT/build/hdmc}
DIR="$ROOT/tools/babylon"
if [ ! -x "$HDMC" ]; then echo "babylon: $HDMC not built" >&2; exit 2; fi
if [ ! -d "$DIR/node_modules/@babylonjs/loaders" ]; then
    echo "babylon: Babylon.js not installed: run 'npm ci --prefix tools/babylon'" >&2
    exit 1
fi
WORK=$(mktemp -d /tmp/hdmc-babylon.XXXXXX)
trap 'rm -rf "$WORK"' EXIT
fail=0
run() { # run DESCRIPTION COMMAND...: must succeed
    d=$1; shift
    if "$@" >"$WORK/log" 2>&1; then echo "ok   $d"; else echo "FAIL $d"; fail=1; fi
    sed 's/^/     /' "$WORK/log"
}
refuse() { # refuse DESCRIPTION COMMAND...: the check must fail (exit 1), naming a FAIL line
    d=$1; shift
    if "$@" >"$WORK/log" 2>&1; then rc=0; else rc=$?; fi
    if [ "$rc" -eq 1 ] && grep -q '^  FAIL' "$WORK/log"; then echo "ok   $d (the check fails, as it must)"
    else echo "FAIL $d: the check did not fail (exit $rc)"; fail=1; fi
    grep '^  FAIL' "$WORK/log" | sed 's/^/     /' || true
}
CHECK="node $DIR/check.mjs"

"$HDMC" sample "$WORK/s" --frames 20 >/dev/null 2>&1
"$HDMC" convert "$WORK/s" "$WORK/a.glb" >/dev/null 2>&1
"$HDMC" decode "$WORK/a.glb" "$WORK/a.plain.glb" >/dev/null 2>&1
"$HDMC" convert "$WORK/s" "$WORK/b.glb" --fallback >/dev/null 2>&1
"$HDMC" decode "$WORK/b.glb" "$WORK/b.plain.glb" >/dev/null 2>&1
"$HDMC" convert "$WORK/s" "$WORK/r.glb" --fallback --raw-base >/dev/null 2>&1
node "$DIR/share_targets.mjs" "$WORK/a.plain.glb" "$WORK/c.glb" >/dev/null

run "compressed (extension required): refused" $CHECK "$WORK/a.glb" --refused
run "hdmc decode output" $CHECK "$WORK/a.plain.glb"
run "--fallback (Draco base)" $CHECK "$WORK/b.glb"
run "--fallback against hdmc decode of it" $CHECK "$WORK/b.glb" --reference "$WORK/b.plain.glb"
run "--fallback --raw-base" $CHECK "$WORK/r.glb"
run "targets sharing one accessor" $CHECK "$WORK/c.glb"

# Negative controls, on copies: one reference coordinate moved by 1e-3 (100 x the tolerance),
# and the first sparse weight value set to 0.5 (no longer one-hot; Babylon plays it as written).
python3 - "$WORK/a.plain.glb" "$WORK/bad-ref.glb" "$WORK/bad-weights.glb" <<'EOF'
import json, struct, sys
src, bad_ref, bad_weights = sys.argv[1:]
b = bytearray(open(src, 'rb').read())
n = struct.unpack_from('<I', b, 12)[0]
j = json.loads(b[20:20 + n])
binoff = 20 + n + 8
def at(bv, off=0):
    return binoff + j['bufferViews'][bv].get('byteOffset', 0) + off
p = j['meshes'][0]['primitives'][0]
acc = j['accessors'][p['targets'][4]['POSITION']]
o = at(acc['bufferView'], acc.get('byteOffset', 0)) + 4 * 3 * 7  # target 4, vertex 7, x
c = bytearray(b); struct.pack_into('<f', c, o, struct.unpack_from('<f', c, o)[0] + 1e-3)
open(bad_ref, 'wb').write(c)
out = j['accessors'][j['animations'][0]['samplers'][0]['output']]
o = at(out['sparse']['values']['bufferView'], out['sparse']['values'].get('byteOffset', 0))
c = bytearray(b); struct.pack_into('<f', c, o, 0.5)
open(bad_weights, 'wb').write(c)
EOF
refuse "reference frame off by 1e-3" $CHECK "$WORK/a.plain.glb" --reference "$WORK/bad-ref.glb"
refuse "weights not one-hot" $CHECK "$WORK/bad-weights.glb"

if [ "$fail" -ne 0 ]; then echo "babylon: FAILED"; exit 1; fi
echo "babylon: all checks passed"
