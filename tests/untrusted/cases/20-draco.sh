# Draco: every input that reaches libdraco's encoder (compare-iframe, encode --draco-base,
# encode --no-meshopt) must end in a clean refusal or a valid file, never a signal. Coordinates
# of ±1.71e38 (finite, but their range overflows float) crashed Draco's entropy coder.
# Valid glTF that Draco cannot code keeps a plain base (accepted, and the output reloads);
# compare-iframe, a Draco benchmark, refuses it.
d="$work/draco"
mkdir -p "$d"
python3 - "$work/plain.gltf" "$d" <<'EOF'
import base64, copy, json, struct, sys
src, out = sys.argv[1], sys.argv[2]
plain = json.load(open(src))
uri = plain["buffers"][0]["uri"]
head, data = uri.split(",", 1)
buf = bytearray(base64.b64decode(data))
F = 3.4028234663852886e38

def accessor(j, i):
    a = j["accessors"][i]
    v = j["bufferViews"][a["bufferView"]]
    return a, v.get("byteOffset", 0) + a.get("byteOffset", 0)

def save(name, j, b):
    j["buffers"][0]["uri"] = head + "," + base64.b64encode(bytes(b)).decode()
    j["buffers"][0]["byteLength"] = len(b)
    open(out + "/" + name + ".gltf", "w").write(json.dumps(j))

def positions(name, fn, extra=None):
    """fn(vertex, [x, y, z]) -> [x, y, z] on the base POSITION; extra(j, b) adds attributes."""
    j, b = copy.deepcopy(plain), bytearray(buf)
    a, off = accessor(j, 0)
    vs = [list(struct.unpack_from("<3f", b, off + 12 * i)) for i in range(a["count"])]
    vs = [fn(i, v) for i, v in enumerate(vs)]
    for i, v in enumerate(vs):
        struct.pack_into("<3f", b, off + 12 * i, *v)
    a["min"] = [min(v[c] for v in vs) for c in range(3)]
    a["max"] = [max(v[c] for v in vs) for c in range(3)]
    if extra:
        extra(j, b)
    save(name, j, b)

def attribute(semantic, kind, fn):
    """Adds a float attribute semantic (VEC2/VEC3) with values fn(vertex)."""
    def add(j, b):
        n = j["accessors"][0]["count"]
        comps = {"VEC2": 2, "VEC3": 3}[kind]
        vals = [fn(i) for i in range(n)]
        off = len(b)
        for v in vals:
            b.extend(struct.pack("<%df" % comps, *v))
        j["bufferViews"].append({"buffer": 0, "byteOffset": off, "byteLength": 4 * comps * n})
        j["accessors"].append({"bufferView": len(j["bufferViews"]) - 1, "componentType": 5126,
                               "count": n, "type": kind,
                               "min": [min(v[c] for v in vals) for c in range(comps)],
                               "max": [max(v[c] for v in vals) for c in range(comps)]})
        j["meshes"][0]["primitives"][0]["attributes"][semantic] = len(j["accessors"]) - 1
    return add

H = 1.71e38
spread = lambda i, v: [(-H if i % 2 else H), v[1], v[2]] if i < 2 else v
positions("huge-x", spread)
positions("huge-y", lambda i, v: [v[0], (-H if i % 2 else H), v[2]] if i < 2 else v)
positions("flt-max-range", lambda i, v: [0.0 if i else F, v[1], v[2]] if i < 2 else v)
positions("half-flt-max", lambda i, v: [(-F / 2 if i % 2 else F / 2), v[1], v[2]] if i < 2 else v)
positions("tiny-range", lambda i, v: [c * 1e-39 for c in v])
positions("huge-x-normal", spread, attribute("NORMAL", "VEC3", lambda i: [0.0, 1.0, 0.0]))
positions("huge-uv", lambda i, v: v,
          attribute("TEXCOORD_0", "VEC2", lambda i: [(-H if i % 2 else H), 0.5]))

# Every triangle degenerate (valid glTF: a, a, b): Draco's Edgebreaker codes none of them.
j, b = copy.deepcopy(plain), bytearray(buf)
a, off = accessor(j, 1)
for t in range(a["count"] // 3):
    struct.pack_into("<3H", b, off + 6 * t, t % 3, t % 3, (t + 1) % 3)
save("degenerate", j, b)

# compare-iframe also reads OBJ sequences.
import os
os.makedirs(out + "/huge-obj", exist_ok=True)
for f in (1, 2):
    open(out + "/huge-obj/%d.obj" % f, "w").write(
        "v -1.71e38 0 0\nv 1.71e38 0 0\nv 0 1 0\nv 0 0 %d\nf 1 2 3\nf 1 3 4\nf 2 4 3\n" % f)
EOF

for n in huge-x huge-y flt-max-range half-flt-max tiny-range huge-x-normal huge-uv degenerate; do
  in="$d/$n.gltf"
  [ -s "$in" ] || { bad "draco: $n.gltf not made"; continue; }
  # compare-iframe codes POSITION only.
  if [ "$n" = huge-uv ]; then
    accepted "compare-iframe $n" "$hdmc" compare-iframe "$in"
  else
    refused "compare-iframe $n" "$n.gltf" "" "$hdmc" compare-iframe "$in"
  fi
  for opt in --draco-base --no-meshopt; do
    rm -f "$d/out.glb"
    accepted "encode $opt $n" "$hdmc" encode "$in" "$d/out.glb" "$opt"
    [ -s "$d/out.glb" ] && accepted "info of encode $opt $n" "$hdmc" info "$d/out.glb"
  done
done
refused "compare-iframe OBJ frames ±1.71e38" "huge-obj" "" "$hdmc" compare-iframe "$d/huge-obj"
# libdraco's entropy coder allocates 4 * 2^bits bytes (4 GB at 30 bits): beyond the budget.
refused "compare-iframe at 30 bits" "plain.gltf" "" "$hdmc" compare-iframe "$work/plain.gltf" \
  --min-bits 30 --max-bits 30
accepted "encode --draco-base --draco-bits 30 (plain base)" "$hdmc" encode "$work/plain.gltf" \
  "$d/out.glb" --draco-base --draco-bits 30 --max-memory 256M
rm -rf "$d"
