# The memory budget holds: every run with --max-memory B either is refused or peaks (resident,
# as GNU time measures it) within B plus the program's own 16 MiB (its code and libraries: a
# run on a tiny file peaks near 8 MiB). Inputs a budget refuses end at once.
own_kib=$((16 * 1024))
# within DESCRIPTION BUDGET_MIB COMMAND...: exit 0 or a refusal of one line, peak within budget.
within() {
  local d=$1 mib=$2 why
  shift 2
  measure "$@" --max-memory "${mib}M"
  why=$(bounds)
  if [ "$rc" -ne 0 ] && [ "$(wc -l <"$work/err")" -ne 1 ]; then why="$why stderr is not one line"; fi
  if [ "$kib" -gt $((mib * 1024 + own_kib)) ]; then why="$why peak ${kib} KiB over ${mib} MiB"; fi
  if [ -n "$why" ]; then bad "$d:$why"; else ok "$d (exit $rc, peak $((kib / 1024)) MiB)"; fi
}
mkdir -p "$work/mem"
"$hdmc" sample "$work/mem/f" --frames 2 --rings 10 --segments 30 >/dev/null 2>&1
"$hdmc" convert "$work/mem/f" "$work/mem/small.gltf" --no-compress >/dev/null 2>&1
python3 - "$work/mem" <<'PY'
import json, sys
d = sys.argv[1]
j = json.load(open(d + "/small.gltf"))
p = j["meshes"][0]["primitives"][0]
acc = p["targets"][0]["POSITION"]
j["meshes"][0].pop("extras", None)
def write(name, targets):
    p["targets"] = targets
    j["meshes"][0]["weights"] = [0] * len(targets)
    json.dump(j, open(d + "/" + name, "w"), separators=(",", ":"))
# Targets sharing one accessor: under 1 MB of JSON, hundreds of MB of frames.
write("shared60k.gltf", [{"POSITION": acc}] * 60000)
write("shared8k.gltf", [{"POSITION": acc}] * 8000)
# Targets of zeros (an accessor without bufferView).
zero = dict(j["accessors"][acc]); zero.pop("bufferView", None); zero.pop("byteOffset", None)
j["accessors"].append(zero)
write("zero60k.gltf", [{"POSITION": len(j["accessors"]) - 1}] * 60000)
# 600 images on one 400 KB view.
j = json.load(open(d + "/small.gltf"))
blob = b"\x89PNG\r\n\x1a\n" + b"\0" * (400 * 1024)
open(d + "/img.bin", "wb").write(blob)
j["buffers"].append({"byteLength": len(blob), "uri": "img.bin"})
j["bufferViews"].append({"buffer": len(j["buffers"]) - 1, "byteLength": len(blob)})
j["images"] = [{"bufferView": len(j["bufferViews"]) - 1, "mimeType": "image/png"}] * 600
json.dump(j, open(d + "/images.gltf", "w"))
PY
# A mesh cache of 200 frames of 2 602 vertices (12.5 MB of targets), compressed too.
"$hdmc" sample "$work/mem/big" --frames 200 --rings 40 --segments 65 >/dev/null 2>&1
"$hdmc" convert "$work/mem/big" "$work/mem/big.glb" --no-compress >/dev/null 2>&1
"$hdmc" encode "$work/mem/big.glb" "$work/mem/bigc.glb" >/dev/null 2>&1
for f in shared60k zero60k shared8k images; do
  for b in 16 64 256; do
    within "encode $f.gltf at ${b} MiB" $b "$hdmc" encode "$work/mem/$f.gltf" "$work/mem/o.glb"
    within "info $f.gltf at ${b} MiB" $b "$hdmc" info "$work/mem/$f.gltf"
  done
done
refused "encode shared60k.gltf with the default budget: refused at once" "shared60k.gltf" \
  "$work/mem/o.glb" "$hdmc" encode "$work/mem/shared60k.gltf" "$work/mem/o.glb"
for b in 16 32 48 64 96 128; do
  within "encode big.glb at ${b} MiB" $b "$hdmc" encode "$work/mem/big.glb" "$work/mem/o.glb"
  within "encode big.glb --structure ipp at ${b} MiB" $b "$hdmc" encode "$work/mem/big.glb" \
    "$work/mem/o.glb" --structure ipp
  within "decode bigc.glb at ${b} MiB" $b "$hdmc" decode "$work/mem/bigc.glb" "$work/mem/o.glb"
  within "eval big.glb bigc.glb at ${b} MiB" $b "$hdmc" eval "$work/mem/big.glb" "$work/mem/bigc.glb"
done
# The budget must let a real job through: the largest one above is accepted.
accepted "encode big.glb at 128 MiB" "$hdmc" encode "$work/mem/big.glb" "$work/mem/o.glb" --max-memory 128M
accepted "decode bigc.glb at 128 MiB" "$hdmc" decode "$work/mem/bigc.glb" "$work/mem/o.glb" --max-memory 128M
rm -rf "$work/mem"
