#!/bin/sh
# Round trip of EXT_hdmc_morph_compression through the Khronos glTF-Validator:
# encode -> validate -> decode -> validate for the shared glTF assets (--raw-base and the default Draco base)
# and for the shared OBJ sequences (hdmc convert), plus the CLI's bad-input contract
# (non-zero exit, one-line message, no output file).
# usage: tests/gltf/roundtrip.sh [path/to/hdmc]   (default: build/hdmc)
# Needs: tools/gltf-validator/node_modules (npm ci --prefix tools/gltf-validator); skips
# without it. Shared data (../shared/data) is optional; its parts skip when it is absent.
set -eu
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
HDMC=${1:-$ROOT/build/hdmc}
VALIDATE="$ROOT/tools/gltf-validator/validate.js"
SHARED=${HDMC_SHARED_DIR:-$ROOT/../shared}
if [ ! -x "$HDMC" ]; then echo "roundtrip: $HDMC not built" >&2; exit 2; fi
if [ ! -d "$ROOT/tools/gltf-validator/node_modules/gltf-validator" ]; then
    echo "roundtrip: SKIPPED: run 'npm ci --prefix tools/gltf-validator' to install the validator"
    exit 0
fi
WORK=$(mktemp -d /tmp/hdmc-roundtrip.XXXXXX)
trap 'rm -rf "$WORK"' EXIT
fail=0
check() { # check DESCRIPTION COMMAND...
    d=$1; shift
    if "$@" >"$WORK/log" 2>&1; then echo "ok   $d"; else echo "FAIL $d"; cat "$WORK/log"; fail=1; fi
}

# The built-in sample as a mesh cache (no shared data needed).
"$HDMC" sample "$WORK/sample" --frames 24 --rings 12 --segments 16 >/dev/null
check "convert sample" "$HDMC" convert "$WORK/sample" "$WORK/sample.glb"
check "validate sample.glb" node "$VALIDATE" "$WORK/sample.glb"
check "decode sample.glb" "$HDMC" decode "$WORK/sample.glb" "$WORK/sample.dec.gltf"
check "validate sample.dec.gltf" node "$VALIDATE" "$WORK/sample.dec.gltf"

# The web pipeline: gltfpack first (quantised int16 targets sharing one strided bufferView with
# the base), then hdmc. The replaced targets' bytes must go, and the decoded file must validate.
GLTFPACK="$ROOT/tools/peers/node_modules/.bin/gltfpack"
if [ -x "$GLTFPACK" ]; then
    "$HDMC" convert "$WORK/sample" "$WORK/plain.glb" --no-compress >/dev/null 2>&1
    check "gltfpack sample" "$GLTFPACK" -i "$WORK/plain.glb" -o "$WORK/packed.glb" -af 0
    check "encode packed.glb" "$HDMC" encode "$WORK/packed.glb" "$WORK/packed.hdmc.glb"
    check "validate packed.hdmc.glb" node "$VALIDATE" "$WORK/packed.hdmc.glb"
    check "hdmc shrinks gltfpack's output" test "$(stat -c %s "$WORK/packed.hdmc.glb")" -lt "$(stat -c %s "$WORK/packed.glb")"
    check "decode packed.hdmc.glb" "$HDMC" decode "$WORK/packed.hdmc.glb" "$WORK/packed.dec.glb"
    check "validate packed.dec.glb" node "$VALIDATE" "$WORK/packed.dec.glb"
    # gltfpack -c: EXT_meshopt_compression input, decoded when hdmc reads it.
    check "gltfpack -c sample" "$GLTFPACK" -i "$WORK/plain.glb" -o "$WORK/packed-c.glb" -af 0 -c
    check "encode packed-c.glb" "$HDMC" encode "$WORK/packed-c.glb" "$WORK/packed-c.hdmc.glb"
    check "validate packed-c.hdmc.glb" node "$VALIDATE" "$WORK/packed-c.hdmc.glb"
    # The views it passes through stay EXT_meshopt_compression, byte for byte as gltfpack coded them.
    check "hdmc shrinks gltfpack -c's output" test "$(stat -c %s "$WORK/packed-c.hdmc.glb")" -lt "$(stat -c %s "$WORK/packed-c.glb")"
    check "decode packed-c.hdmc.glb" "$HDMC" decode "$WORK/packed-c.hdmc.glb" "$WORK/packed-c.dec.glb"
    check "validate packed-c.dec.glb" node "$VALIDATE" "$WORK/packed-c.dec.glb"
else
    echo "skip gltfpack pipeline: run 'npm ci --prefix tools/peers' to install gltfpack"
fi

# Bad input: non-zero exit, message, and no output file.
printf '{"asset":{"version":"2.0"},"meshes":[' >"$WORK/bad.gltf"
if "$HDMC" encode "$WORK/bad.gltf" "$WORK/bad.out.glb" 2>"$WORK/err"; then
    echo "FAIL bad JSON accepted"; fail=1
elif [ -e "$WORK/bad.out.glb" ] || ! grep -q "bad JSON" "$WORK/err"; then
    echo "FAIL bad JSON: output written or unclear message"; cat "$WORK/err"; fail=1
else
    echo "ok   bad JSON refused: $(cat "$WORK/err")"
fi

if [ -d "$SHARED/data/gltf" ]; then
    for f in Horse flamingo RobotExpressive; do
        in="$SHARED/data/gltf/$f.glb"
        # default: base in the stream, other attributes EXT_meshopt_compression
        for variant in plain default draco; do
            opt="--raw-base"; [ $variant = default ] && opt=""; [ $variant = draco ] && opt="--no-meshopt"
            out="$WORK/$f.$variant.glb"
            check "encode $f $opt" "$HDMC" encode "$in" "$out" $opt
            # RobotExpressive.glb itself has 752 validator errors (non-normalised skin weights
            # from FBX2glTF): outputs must add none.
            check "validate $f.$variant.glb" node "$VALIDATE" --baseline "$in" "$out"
            check "decode $f.$variant.glb" "$HDMC" decode "$out" "$WORK/$f.$variant.dec.glb"
            check "validate $f.$variant.dec.glb" node "$VALIDATE" --baseline "$in" "$WORK/$f.$variant.dec.glb"
        done
    done
else
    echo "skip shared glTF assets: $SHARED/data/gltf is absent"
fi

if [ -d "$SHARED/data/sequences" ]; then
    for s in horse-gallop pcow chickenCrossing; do
        mkdir -p "$WORK/seq"
        tar xJf "$SHARED/data/sequences/$s.tar.xz" -C "$WORK/seq"
        check "convert $s" "$HDMC" convert "$WORK/seq/$s" "$WORK/$s.glb"
        check "validate $s.glb" node "$VALIDATE" "$WORK/$s.glb"
        check "decode $s.glb" "$HDMC" decode "$WORK/$s.glb" "$WORK/$s.dec.glb"
        check "validate $s.dec.glb" node "$VALIDATE" "$WORK/$s.dec.glb"
        rm -rf "$WORK/seq"
    done
else
    echo "skip shared sequences: $SHARED/data/sequences is absent"
fi

if [ $fail -ne 0 ]; then echo "roundtrip: FAILED"; exit 1; fi
echo "roundtrip: all passed"
