#!/bin/bash
# NORMAL morph targets (issue #16): hdmc encode against gltfpack -cc on mesh caches that carry
# NORMAL targets, at several position steps, each output decoded by its own decoder and measured
# against the input by tools/normals/measure.mjs.
#
#   tools/normals/run.sh HDMC_BINARY WORK_DIR FRAMES_DIR...
#
# For every OBJ sequence FRAMES_DIR (named by its folder) two inputs are made in WORK_DIR:
#   NAME.blender.glb    tools/blender/export_mesh_cache.py through Blender's exporter at its
#                       defaults (skipped, with a note, when `blender` is not installed)
#   NAME.generator.glb  hdmc convert --with-normals --no-compress (the CI-light stand-in)
# and every input is encoded by
#   hdmc encode IN OUT [--step diag/K] [--normal-step S] [--normals drop|keep]   then hdmc decode
#     (the --normals drop output is also measured with normals recomputed from its positions)
#   gltfpack -i IN -o OUT -cc [-vp B]                                              (decoded by MeshoptDecoder)
# Appends one JSON line per output to WORK_DIR/results.jsonl: sizes as written and gzip -9, the
# measure.mjs figures, and for hdmc the encoder's own --json report.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
[ $# -ge 3 ] || { echo "usage: $0 HDMC_BINARY WORK_DIR FRAMES_DIR..." >&2; exit 2; }
hdmc="$(realpath "$1")"; work="$2"; shift 2
gltfpack="$root/tools/peers/node_modules/.bin/gltfpack"
[ -x "$gltfpack" ] || { echo "$0: $gltfpack missing (run npm ci in tools/peers)" >&2; exit 1; }
mkdir -p "$work"
out="$work/results.jsonl"

# diag/K divisors for the position step (1000 is hdmc's default, 600 brackets gltfpack -vp 10; the rest bracket its
# default 14-bit RMS) and the normal steps tried at one of them.
divisors="${DIVISORS:-600 1000 8000 12000 16000 24000}"
normal_divisor="${NORMAL_DIVISOR:-12000}"
normal_steps="${NORMAL_STEPS:-0.015625 0.0078125 0.001953125}"

record() { # seq input codec variant args file encoder-json|null decoded-file [measure.mjs option]
  local seq="$1" input="$2" codec="$3" variant="$4" args="$5" file="$6" enc="$7" decoded="$8"
  local bytes gz m
  bytes=$(stat -c %s "$file")
  gz=$(gzip -9 -c "$file" | wc -c)
  m=$(node "$here/measure.mjs" "$work/$seq.$input.glb" "$decoded" ${9:-})
  node -e '
    const [seq, input, codec, variant, args, bytes, gz, m, enc] = process.argv.slice(1);
    process.stdout.write(JSON.stringify({ seq, input, codec, variant, args, bytes: +bytes, gzip_bytes: +gz,
      ...JSON.parse(m), encoder: JSON.parse(enc) }) + "\n");' \
    "$seq" "$input" "$codec" "$variant" "$args" "$bytes" "$gz" "$m" "$enc" >> "$out"
  echo "  $codec $variant: $bytes B, gzip $gz B"
}

for frames in "$@"; do
  seq="$(basename "$(realpath "$frames")")"
  inputs=()
  if command -v blender > /dev/null; then
    blender -b --factory-startup --python "$root/tools/blender/export_mesh_cache.py" -- "$frames" "$work/$seq.blender.glb" \
      > "$work/$seq.blender.log" 2>&1 || { echo "$seq: Blender export failed, see $work/$seq.blender.log" >&2; exit 1; }
    inputs+=(blender)
  else
    echo "$seq: blender not installed, generator input only" >&2
  fi
  "$hdmc" convert "$frames" "$work/$seq.generator.glb" --with-normals --no-compress > /dev/null
  inputs+=(generator)
  for input in "${inputs[@]}"; do
    in="$work/$seq.$input.glb"
    echo "$seq $input: $(stat -c %s "$in") B"
    node "$root/tools/gltf-validator/validate.js" "$in" > "$work/$seq.$input.validator.txt" 2>&1 || true
    node -e '
      const [seq, input, file, bytes, gz, v] = process.argv.slice(1);
      process.stdout.write(JSON.stringify({ seq, input, codec: "input", variant: "input", bytes: +bytes, gzip_bytes: +gz,
        validator: v.trim() }) + "\n");' \
      "$seq" "$input" "$in" "$(stat -c %s "$in")" "$(gzip -9 -c "$in" | wc -c)" "$(cat "$work/$seq.$input.validator.txt")" >> "$out"
    diag=$(node "$here/measure.mjs" "$in" "$in" | node -e 'let s="";process.stdin.on("data",d=>s+=d).on("end",()=>console.log(JSON.parse(s).bounding_box_diagonal))')

    for vp in 14 10; do
      o="$work/$seq.$input.gltfpack-vp$vp.glb"
      "$gltfpack" -i "$in" -o "$o" -cc -vp $vp > /dev/null
      variant="-cc"; [ $vp = 14 ] || variant="-cc -vp $vp"
      record "$seq" "$input" gltfpack "$variant" "-i IN -o OUT $variant" "$o" null "$o"
    done

    encode() { # variant args...
      local variant="$1"; shift
      local o="$work/$seq.$input.hdmc.${variant//[\/ ]/_}.glb"
      local enc
      enc=$("$hdmc" encode "$in" "$o" --json "$@")
      "$hdmc" decode "$o" "$o.decoded.glb" > /dev/null
      record "$seq" "$input" hdmc "$variant" "$*" "$o" "$enc" "$o.decoded.glb"
    }
    for k in $divisors; do
      if [ "$k" = 1000 ]; then encode default; else encode "diag/$k" --step "$(node -e "console.log(($diag/$k).toPrecision(4))")"; fi
    done
    s="$(node -e "console.log(($diag/$normal_divisor).toPrecision(4))")"
    for ns in $normal_steps; do encode "diag/$normal_divisor normal-step $ns" --step "$s" --normal-step "$ns"; done
    encode "diag/$normal_divisor normals keep" --step "$s" --normals keep
    encode "diag/$normal_divisor normals drop" --step "$s" --normals drop
    # The same file shaded as a runtime that recomputes normals would (area-weighted).
    o="$work/$seq.$input.hdmc.diag_${normal_divisor}_normals_drop.glb"
    record "$seq" "$input" hdmc "diag/$normal_divisor normals drop, recomputed" "--step $s --normals drop" "$o" \
      "$(sed -n '$p' "$out" | node -e 'let s="";process.stdin.on("data",d=>s+=d).on("end",()=>console.log(JSON.stringify(JSON.parse(s).encoder)))')" \
      "$o.decoded.glb" --recompute-normals
    encode "default normals drop" --normals drop
  done
done
