# eval of a Draco base matches its points to the original's vertices: the originals below are
# plain.gltf with its base moved (python3), the decoded files Draco bases that `hdmc encode
# --draco-base` makes. Shapes that made the old grid search walk ever larger cubes of cells (a
# line: over 60 s for 50 vertices), points far from every vertex, huge and widely spread
# coordinates, coincident and duplicate vertices, points no search can tell apart: each ends
# within the bounds, matched or refused in one line naming the decoded file.
cat >"$work/eval_base.py" <<'EOF'
# python3 eval_base.py IN.gltf OUT.gltf SHAPE: IN (one primitive, buffer as a data URI) with the
# base POSITION reshaped; "dup" also copies the targets of every even vertex to the next.
import base64, json, struct, sys
src, dst, shape = sys.argv[1:4]
j = json.load(open(src))
buf = bytearray(base64.b64decode(j['buffers'][0]['uri'].split(',', 1)[1]))
prim = j['meshes'][0]['primitives'][0]
def view(a):
    acc = j['accessors'][a]
    bv = j['bufferViews'][acc['bufferView']]
    return acc, bv.get('byteOffset', 0) + acc.get('byteOffset', 0)
acc, off = view(prim['attributes']['POSITION'])
n = acc['count']
pts = [list(struct.unpack_from('<3f', buf, off + 12 * i)) for i in range(n)]
targets = [view(t['POSITION']) for t in prim['targets']]
for i, p in enumerate(pts):
    if shape == 'line': p[:] = [i / n, 0.0, 0.0]
    elif shape == 'far': p[0] += 1e6
    elif shape == 'huge': p[:] = [3e38 if c > 0 else -3e38 for c in p]
    elif shape == 'wide' and i == 0: p[:] = [1e30, -1e30, 1e30]
    elif shape == 'point': p[:] = [0.25, 0.25, 0.25]
    elif shape == 'sphere':
        r = sum(c * c for c in p) ** 0.5 or 1
        p[:] = [100.0, 0.0, 0.0] if i == 0 else [c / r for c in p]
    elif shape == 'centre': p[:] = [c * 1e-4 for c in p]
    elif shape == 'dup' and i % 2: p[:] = pts[i - 1]
    struct.pack_into('<3f', buf, off + 12 * i, *p)
if shape == 'dup':
    for _, toff in targets:
        for i in range(1, n, 2):
            buf[toff + 12 * i:toff + 12 * i + 12] = buf[toff + 12 * (i - 1):toff + 12 * i]
for a, o in [(acc, off)] + targets:
    v = [struct.unpack_from('<3f', buf, o + 12 * i) for i in range(n)]
    a['min'] = [min(q[c] for q in v) for c in range(3)]
    a['max'] = [max(q[c] for q in v) for c in range(3)]
j['buffers'][0]['uri'] = 'data:application/octet-stream;base64,' + base64.b64encode(bytes(buf)).decode()
json.dump(j, open(dst, 'w'))
EOF
eval_shape() { python3 "$work/eval_base.py" "$1" "$work/e-$3.gltf" "$2"; }
"$hdmc" encode "$work/plain.gltf" "$work/e-draco.glb" --draco-base >/dev/null 2>&1
for s in line far huge wide point dup; do eval_shape "$work/plain.gltf" $s $s; done
accepted "eval: plain.gltf against its Draco base" "$hdmc" eval "$work/plain.gltf" "$work/e-draco.glb"
refused "eval: original on a line, Draco base a sphere (the old search: over 60 s)" \
  "$work/e-draco.glb" "" "$hdmc" eval "$work/e-line.gltf" "$work/e-draco.glb"
refused "eval: every point far from every original vertex" \
  "$work/e-draco.glb" "" "$hdmc" eval "$work/e-far.gltf" "$work/e-draco.glb"
refused "eval: original at +-3e38" \
  "$work/e-draco.glb" "" "$hdmc" eval "$work/e-huge.gltf" "$work/e-draco.glb"
refused "eval: original all in one point, Draco base a sphere" \
  "$work/e-draco.glb" "" "$hdmc" eval "$work/e-point.gltf" "$work/e-draco.glb"
accepted "eval: one original vertex 1e30 away, the rest clustered" \
  "$hdmc" eval "$work/e-wide.gltf" "$work/e-draco.glb" --json
# Originals against their own Draco bases: matched whatever the shape.
for s in line point dup; do
  "$hdmc" encode "$work/e-$s.gltf" "$work/e-$s.glb" --draco-base >/dev/null 2>&1
done
accepted "eval: a line against its Draco base" "$hdmc" eval "$work/e-line.gltf" "$work/e-line.glb"
accepted "eval: all vertices in one point (told apart by the targets) against its Draco base" \
  "$hdmc" eval "$work/e-point.gltf" "$work/e-point.glb"
accepted "eval: every vertex twice against its Draco base" \
  "$hdmc" eval "$work/e-dup.gltf" "$work/e-dup.glb"
# 4802 vertices on a unit sphere (one 100 away) against a Draco base of points about its centre:
# every vertex about as near each point, so no pruning helps; refused at the step budget.
"$hdmc" sample "$work/e-frames" --frames 6 --rings 60 --segments 80 >/dev/null 2>&1
"$hdmc" convert "$work/e-frames" "$work/e-big.gltf" --no-compress >/dev/null 2>&1
eval_shape "$work/e-big.gltf" sphere sphere
eval_shape "$work/e-big.gltf" centre centre
"$hdmc" encode "$work/e-centre.gltf" "$work/e-centre.glb" --draco-base >/dev/null 2>&1
refused "eval: points at a sphere's centre, its 4802 vertices equally near" \
  "$work/e-centre.glb" "" "$hdmc" eval "$work/e-sphere.gltf" "$work/e-centre.glb"
rm -rf "$work"/e-* "$work/eval_base.py"
