#!/usr/bin/env bash
# Hostile and unusual inputs to the hdmc command line (issue #15): every bad input must end
# with a non-zero exit, exactly one line on stderr that names the file, within 2 s and 256 MB,
# and with no output (nor temporary file) left behind. Every input is generated here.
# usage: tests/cli/hostile_test.sh path/to/hdmc
set -uo pipefail
hdmc=${1:?usage: hostile_test.sh path/to/hdmc}
work=$(mktemp -d /tmp/hdmc-hostile.XXXXXX)
trap 'rm -rf "$work"' EXIT
passed=0 failed=0
ok() { echo "ok   $1"; passed=$((passed + 1)); }
bad() { echo "FAIL $1"; failed=$((failed + 1)); }

max_kib=$((256 * 1024))
# Peak memory from GNU time when it is installed (tools/install-deps.sh), else a 256 MB
# address-space limit, under which an input that needs more fails with "out of memory", a line
# that does not name the file, so the case fails either way.
have_time=0
[ -x /usr/bin/time ] && have_time=1

# refused DESCRIPTION NAME OUTPUT COMMAND...: NAME must appear in the one line on stderr;
# OUTPUT (a file or folder, may be empty) must not exist afterwards, nor a temporary file of it
# (.OUTPUT.tmp-*, or OUTPUT.tmp-* as earlier versions named them).
refused() {
  local d=$1 name=$2 out=$3 rc
  shift 3
  if [ "$have_time" = 1 ]; then
    /usr/bin/time -o "$work/mem" -f %M timeout 2 "$@" >"$work/out.txt" 2>"$work/err.txt"
    rc=$?
  else
    (ulimit -v "$max_kib" && exec timeout 2 "$@") >"$work/out.txt" 2>"$work/err.txt"
    rc=$?
  fi
  if [ $rc -eq 0 ]; then bad "$d (exit 0)"; return; fi
  if [ $rc -eq 124 ]; then bad "$d (still running after 2 s)"; return; fi
  if [ $rc -ge 128 ]; then bad "$d (killed by signal $((rc - 128)))"; return; fi
  if [ "$(wc -l <"$work/err.txt")" -ne 1 ]; then
    bad "$d (stderr is not one line)"; cat "$work/err.txt"; return
  fi
  if ! grep -qF -- "$name" "$work/err.txt"; then
    bad "$d (the message does not name $name)"; cat "$work/err.txt"; return
  fi
  if [ "$have_time" = 1 ]; then
    local kib
    kib=$(tail -n 1 "$work/mem")
    if [ "$kib" -ge "$max_kib" ]; then bad "$d (peak memory $kib KiB)"; return; fi
  fi
  if [ -n "$out" ]; then
    # Each name on its own: ls -d of several fails when any one is missing.
    local left=() f
    for f in "$out" "$out".tmp-* "$(dirname "$out")/.$(basename "$out")".tmp-*; do
      if [ -e "$f" ] || [ -L "$f" ]; then left+=("$f"); fi
    done
    if [ ${#left[@]} -gt 0 ]; then bad "$d (output left: ${left[*]})"; return; fi
  fi
  ok "$d: $(cat "$work/err.txt")"
}

"$hdmc" sample "$work/frames" --frames 6 --rings 6 --segments 8 >/dev/null 2>&1
"$hdmc" encode "$work/frames" "$work/good.hdmc" --json >/dev/null 2>&1
[ -s "$work/good.hdmc" ] || { echo "FAIL cannot make the inputs"; exit 1; }
frame_count=$(ls "$work/frames" | wc -l)

# An OBJ sequence without faces: paper mode codes it, best mode (the default) cannot.
mkdir "$work/nofaces"
for f in "$work/frames"/*.obj; do grep '^v ' "$f" >"$work/nofaces/$(basename "$f")"; done
refused "encode: no faces (best mode)" nofaces "$work/o1.hdmc" \
  "$hdmc" encode "$work/nofaces" "$work/o1.hdmc"
grep -q -- "--mode paper" "$work/err.txt" && ok "the message suggests --mode paper" ||
  bad "the message suggests --mode paper"
"$hdmc" encode "$work/nofaces" "$work/o1.hdmc" --mode paper --json >/dev/null 2>&1 &&
  ok "encode: no faces, --mode paper codes it" || bad "encode: no faces, --mode paper codes it"
rm -f "$work/o1.hdmc"
refused "convert: no faces" nofaces "$work/o1.glb" "$hdmc" convert "$work/nofaces" "$work/o1.glb"

# A folder named like a frame.
mkdir "$work/dirobj"
cp "$work/frames"/1.obj "$work/frames"/3.obj "$work/dirobj/"
mkdir "$work/dirobj/2.obj"
refused "encode: a folder named 2.obj" "dirobj/2.obj" "$work/o2.hdmc" \
  "$hdmc" encode "$work/dirobj" "$work/o2.hdmc"
refused "eval: a folder named 2.obj" "dirobj/2.obj" "" "$hdmc" eval "$work/dirobj" "$work/frames"

# A UTF-8 byte order mark is valid, unusual input: the first vertex must not be lost.
mkdir "$work/bom"
cp "$work/frames"/*.obj "$work/bom/"
printf '\357\273\277' | cat - "$work/frames/1.obj" >"$work/bom/1.obj"
"$hdmc" eval "$work/frames" "$work/bom" --json >"$work/bom.json" 2>"$work/err.txt"
python3 -c "import json,sys; j=json.load(open('$work/bom.json')); sys.exit(0 if j['rms'] == 0 and j['frames'] == $frame_count else 1)" 2>/dev/null &&
  ok "a BOM at the start of an OBJ file is skipped (same vertices)" ||
  { bad "a BOM at the start of an OBJ file is skipped (same vertices)"; cat "$work/err.txt"; }

# A 'v' line that does not parse names the file and line.
mkdir "$work/badv"
cp "$work/frames"/*.obj "$work/badv/"
sed -i '3s/.*/v 0.5 0.25/' "$work/badv/2.obj"
refused "encode: a 'v' line with two numbers" "badv/2.obj:3" "$work/o3.hdmc" \
  "$hdmc" encode "$work/badv" "$work/o3.hdmc"
sed -i '3s/.*/v 1e60 0 0/' "$work/badv/2.obj"
refused "encode: a 'v' coordinate beyond float" "badv/2.obj:3" "$work/o3.hdmc" \
  "$hdmc" encode "$work/badv" "$work/o3.hdmc"

# Steps the data cannot use: the message says which way and the range that works.
refused "encode --step 1e-30" "frames" "$work/o4.hdmc" \
  "$hdmc" encode "$work/frames" "$work/o4.hdmc" --step 1e-30
grep -q "too small.*use a step in \[" "$work/err.txt" && ok "the message says too small, and the range" ||
  bad "the message says too small, and the range"
refused "encode --step 1e300" "frames" "$work/o4.hdmc" \
  "$hdmc" encode "$work/frames" "$work/o4.hdmc" --step 1e300
grep -q "too large.*use a step in \[" "$work/err.txt" && ok "the message says too large, and the range" ||
  bad "the message says too large, and the range"
refused "convert --step 1e300" "frames" "$work/o4.glb" \
  "$hdmc" convert "$work/frames" "$work/o4.glb" --step 1e300
# The range the message gives must work at both ends.
range=$(sed -n 's/.*use a step in \[\([^,]*\), \([^]]*\)\].*/\1 \2/p' "$work/err.txt")
for s in $range; do
  "$hdmc" encode "$work/frames" "$work/o5.hdmc" --step "$s" --json >/dev/null 2>&1 &&
    ok "encode --step $s (an end of the range given) works" ||
    bad "encode --step $s (an end of the range given) works"
done

# A corrupt stream (one byte flipped in the middle) and a truncated one.
size=$(stat -c %s "$work/good.hdmc")
cp "$work/good.hdmc" "$work/flip.hdmc"
at=$((size / 2))
byte=$(od -An -tu1 -j "$at" -N1 "$work/flip.hdmc" | tr -d ' ')
printf "$(printf '\\%03o' $((byte ^ 0x55)))" |
  dd of="$work/flip.hdmc" bs=1 seek="$at" conv=notrunc status=none
cmp -s "$work/good.hdmc" "$work/flip.hdmc" && bad "the flipped stream differs"
head -c $((size * 2 / 3)) "$work/good.hdmc" >"$work/cut.hdmc"
mkdir "$work/existing"
for s in flip cut; do
  refused "decode: $s.hdmc" "$s.hdmc" "$work/dec-$s" "$hdmc" decode "$work/$s.hdmc" "$work/dec-$s"
  refused "decode into an existing folder: $s.hdmc" "$s.hdmc" "" \
    "$hdmc" decode "$work/$s.hdmc" "$work/existing"
  [ -z "$(ls -A "$work/existing")" ] && ok "the existing folder is still empty" ||
    bad "the existing folder is still empty: $(ls "$work/existing" | tr '\n' ' ')"
  refused "info: $s.hdmc" "$s.hdmc" "" "$hdmc" info "$work/$s.hdmc"
  refused "eval: $s.hdmc" "$s.hdmc" "" "$hdmc" eval "$work/frames" "$work/$s.hdmc"
  refused "simulate-loss: $s.hdmc" "$s.hdmc" "" \
    "$hdmc" simulate-loss "$work/$s.hdmc" --loss-rate 0.1 --json
done

# A header with a valid CRC that claims 2^24 vertices over the payload of a few: V cannot be
# checked against the bytes (an all-zero frame costs one byte for any V), so the default budget
# must refuse it before the decoder or the output is sized on it.
python3 - "$work/good.hdmc" "$work/hugev.hdmc" <<'PY'
import struct, sys, zlib
b = bytearray(open(sys.argv[1], "rb").read())
struct.pack_into("<I", b, 8, 1 << 24)                      # vertex_count
struct.pack_into("<I", b, 36, zlib.crc32(bytes(b[:36])))  # the header's CRC-32
open(sys.argv[2], "wb").write(b)
PY
refused "decode: a header claiming 2^24 vertices" "hugev.hdmc" "$work/dec-hugev" \
  "$hdmc" decode "$work/hugev.hdmc" "$work/dec-hugev"
refused "info: a header claiming 2^24 vertices" "hugev.hdmc" "" "$hdmc" info "$work/hugev.hdmc"
refused "eval: a header claiming 2^24 vertices" "hugev.hdmc" "" \
  "$hdmc" eval "$work/frames" "$work/hugev.hdmc"
refused "simulate-loss: a header claiming 2^24 vertices" "hugev.hdmc" "" \
  "$hdmc" simulate-loss "$work/hugev.hdmc" --loss-rate 0.1 --json

# The same with 2^26 triangles over a connectivity block of a few, in paper and best mode: the
# block decodes to an impossible index long before 2^26 of them (the issue measured 793 MB).
for mode in paper best; do
  "$hdmc" encode "$work/frames" "$work/t-$mode.hdmc" --mode $mode --json >/dev/null
  python3 - "$work/t-$mode.hdmc" "$work/huget-$mode.hdmc" <<'PY'
import struct, sys, zlib
b = bytearray(open(sys.argv[1], "rb").read())
struct.pack_into("<I", b, 16, 1 << 26)                     # triangle_count
struct.pack_into("<I", b, 36, zlib.crc32(bytes(b[:36])))  # the header's CRC-32
open(sys.argv[2], "wb").write(b)
PY
  refused "decode: a $mode header claiming 2^26 triangles" "huget-$mode.hdmc" "$work/dec-huget" \
    "$hdmc" decode "$work/huget-$mode.hdmc" "$work/dec-huget"
done

# Budgets: a sequence, a stream and a glTF file over --max-memory are refused before loading.
refused "encode: a sequence over --max-memory 4K" "frames" "$work/o6.hdmc" \
  "$hdmc" encode "$work/frames" "$work/o6.hdmc" --max-memory 4K
grep -q -- "--max-memory" "$work/err.txt" && ok "the message names --max-memory" ||
  bad "the message names --max-memory"
refused "decode: a stream over --max-memory 4K" "good.hdmc" "$work/dec-budget" \
  "$hdmc" decode "$work/good.hdmc" "$work/dec-budget" --max-memory 4K
# Its decoded frames fit in 20K, its decoder (64 KiB of fixed tables alone) does not.
refused "decode: a decoder over --max-memory 20K" "good.hdmc" "$work/dec-budget" \
  "$hdmc" decode "$work/good.hdmc" "$work/dec-budget" --max-memory 20K
refused "info: a decoder over --max-memory 20K" "good.hdmc" "" \
  "$hdmc" info "$work/good.hdmc" --max-memory 20K
# 1000 targets of 999 vertices, all naming the POSITION accessor: 12 MB decoded, 12 KB on disk.
python3 - "$work/targets.gltf" <<'PY'
import base64, json, struct, sys
V, T = 999, 1000
pos = b"".join(struct.pack("<3f", (i % 37) * 0.01, (i // 37) * 0.01, 0.0) for i in range(V))
json.dump({"asset": {"version": "2.0"},
           "buffers": [{"byteLength": len(pos),
                        "uri": "data:application/octet-stream;base64," + base64.b64encode(pos).decode()}],
           "bufferViews": [{"buffer": 0, "byteLength": len(pos)}],
           "accessors": [{"bufferView": 0, "componentType": 5126, "count": V, "type": "VEC3",
                          "min": [0, 0, 0], "max": [0.36, 0.26, 0]}],
           "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "targets": [{"POSITION": 0}] * T}]}],
           "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}], "scene": 0}, open(sys.argv[1], "w"))
PY
refused "glTF encode: targets over --max-memory 1M" "targets.gltf" "$work/o7.glb" \
  "$hdmc" encode "$work/targets.gltf" "$work/o7.glb" --max-memory 1M
refused "glTF decode: targets over --max-memory 1M" "targets.gltf" "$work/o8.glb" \
  "$hdmc" decode "$work/targets.gltf" "$work/o8.glb" --max-memory 1M
refused "glTF info: targets over --max-memory 1M" "targets.gltf" "" \
  "$hdmc" info "$work/targets.gltf" --max-memory 1M
refused "--max-memory with a bad suffix" "--max-memory" "$work/o9.hdmc" \
  "$hdmc" encode "$work/frames" "$work/o9.hdmc" --max-memory 2Q

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
