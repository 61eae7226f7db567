#!/usr/bin/env bash
# Makes the fuzzers' seed corpora and regression inputs in BUILD_DIR/fuzz-seeds (nothing is
# committed: everything is generated from the hdmc CLI, tests/golden and ../shared/data):
#   decode/   stream seeds (tests/golden)                          for fuzz_decode
#   gltf/     small .glb/.gltf files, compressed and plain          for fuzz_gltf_read/_encode
#   obj/      OBJ frames joined by NUL bytes (fuzz_obj's input)     for fuzz_obj
#   regress-gltf/, regress-obj/  the hostile inputs, rebuilt by seeds/hostile.py and uris.py:
#             run once each by tools/test.sh (larger than -max_len, so not fuzz seeds)
# usage: tools/fuzz/make_seeds.sh BUILD_DIR   (BUILD_DIR/hdmc must exist: target hdmc_tool)
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
build="$(cd "${1:?usage: make_seeds.sh BUILD_DIR}" && pwd)"
hdmc="$build/hdmc"
[ -x "$hdmc" ] || { echo "make_seeds.sh: $hdmc missing (build target hdmc_tool)" >&2; exit 1; }
out="$build/fuzz-seeds"
rm -rf "$out"
mkdir -p "$out"/{decode,gltf,obj,regress-gltf,regress-obj}
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

cp "$root"/tests/golden/*.hdmc "$out/decode/"

# Small sequences from the built-in sample: a few vertices and frames keep every seed in the
# fuzzers' -max_len and each execution fast.
"$hdmc" sample "$tmp/s4" --frames 4 --rings 3 --segments 5 --json >/dev/null
"$hdmc" sample "$tmp/s3" --frames 3 --rings 4 --segments 4 --json >/dev/null
"$hdmc" sample "$tmp/s2" --frames 2 --rings 2 --segments 3 --json >/dev/null
g="$out/gltf"
"$hdmc" convert "$tmp/s4" "$g/s4.glb" --json >/dev/null
"$hdmc" convert "$tmp/s4" "$g/s4.gltf" --json >/dev/null
"$hdmc" convert "$tmp/s4" "$g/s4-plain.glb" --no-compress --json >/dev/null
"$hdmc" convert "$tmp/s4" "$g/s4-plain.gltf" --no-compress --json >/dev/null
"$hdmc" convert "$tmp/s4" "$g/s4-draco.glb" --draco-base --json >/dev/null
"$hdmc" convert "$tmp/s4" "$g/s4-fallback.gltf" --fallback --json >/dev/null
# A NORMAL attribute besides POSITION: EXT_meshopt_compression views (and a fallback buffer).
"$hdmc" convert "$tmp/s4" "$g/s4-normals.glb" --with-normals --json >/dev/null
"$hdmc" convert "$tmp/s4" "$g/s4-normals.gltf" --with-normals --json >/dev/null
"$hdmc" convert "$tmp/s3" "$g/s3-paper-ipp.glb" --mode paper --structure ipp --json >/dev/null
"$hdmc" convert "$tmp/s3" "$g/s3-ltr.gltf" --structure ltr --ltr-period 2 --json >/dev/null
"$hdmc" convert "$tmp/s2" "$g/s2-plain.gltf" --no-compress --json >/dev/null
"$hdmc" convert "$tmp/s2" "$g/s2-hmocc.glb" --structure hmocc --json >/dev/null

# fuzz_obj splits its input at NUL bytes into 1.obj, 2.obj ...
join_frames() { # OUT FILE...
    local o="$1"
    shift
    : >"$o"
    local first=1
    for f in "$@"; do
        [ $first = 1 ] || printf '\0' >>"$o"
        cat "$f" >>"$o"
        first=0
    done
}
join_frames "$out/obj/s2" "$tmp/s2/1.obj" "$tmp/s2/2.obj"
join_frames "$out/obj/s3" "$tmp/s3/1.obj" "$tmp/s3/2.obj" "$tmp/s3/3.obj"
join_frames "$out/obj/s4" "$tmp/s4/1.obj" "$tmp/s4/2.obj" "$tmp/s4/3.obj" "$tmp/s4/4.obj"
cp "$tmp/s2/1.obj" "$out/obj/one-frame"

python3 "$root/tools/fuzz/seeds/hostile.py" "$out" "$g/s4-plain.gltf" "$g/s4.gltf" \
    "$root/../shared/data/gltf"
python3 "$root/tools/fuzz/seeds/uris.py" "$out" "$g/s4-plain.gltf"
for d in decode gltf obj regress-gltf regress-obj; do
    printf '%s: %s files\n' "$d" "$(ls "$out/$d" | wc -l)"
done
