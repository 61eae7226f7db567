#!/usr/bin/env python3
"""Writes the hostile inputs of issue #15, meshes libdraco's encoder cannot code, and shrunk
copies of the shared glTF assets.

usage: hostile.py OUT_DIR PLAIN.gltf COMPRESSED.gltf SHARED_GLTF_DIR
  PLAIN.gltf / COMPRESSED.gltf: small mesh caches made by `hdmc convert` (data-URI buffers)
  OUT_DIR/regress-gltf, OUT_DIR/regress-obj: one file per reproducer (the class of the bug in the
    name); each must end in a clean error or a bounded success, never a crash
  OUT_DIR/gltf: shrunk copies of the shared assets (their JSON structure with every accessor cut
    to a few elements), so skins, materials, images and animations reach the fuzzers within
    -max_len; skipped when the shared data is absent
Called by make_seeds.sh; nothing it writes is committed.
"""
import base64
import copy
import json
import os
import struct
import sys


def write(path, data):
    with open(path, "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def gltf_variants(plain, compressed):
    """name -> document or raw text."""
    v = {}

    def mutate(base, name, fn):
        j = copy.deepcopy(base)
        fn(j)
        v[name] = j

    # Out-of-range indices, one per kind of reference (issue item 1 and its class).
    mutate(plain, "index-accessor-bufferview-999", lambda j: j["accessors"][2].update(bufferView=999))
    mutate(plain, "index-accessor-bufferview-1e9", lambda j: j["accessors"][3].update(bufferView=10**9))
    mutate(plain, "index-sparse-indices-bufferview",
           lambda j: j["accessors"][6]["sparse"]["indices"].update(bufferView=999))
    mutate(plain, "index-sparse-values-bufferview",
           lambda j: j["accessors"][6]["sparse"]["values"].update(bufferView=10**9))
    mutate(plain, "index-bufferview-buffer", lambda j: j["bufferViews"][2].update(buffer=7))
    mutate(plain, "index-target-accessor",
           lambda j: j["meshes"][0]["primitives"][0]["targets"][0].update(POSITION=999))
    mutate(plain, "index-indices-accessor",
           lambda j: j["meshes"][0]["primitives"][0].update(indices=999))
    mutate(plain, "index-node-mesh", lambda j: j["nodes"][0].update(mesh=999))
    mutate(plain, "index-scene-node", lambda j: j["scenes"][0].update(nodes=[999]))
    mutate(plain, "index-material", lambda j: j["meshes"][0]["primitives"][0].update(material=999))
    mutate(plain, "index-animation-node",
           lambda j: j["animations"][0]["channels"][0]["target"].update(node=999))
    mutate(plain, "index-animation-sampler",
           lambda j: j["animations"][0]["channels"][0].update(sampler=999))
    mutate(plain, "index-sampler-input",
           lambda j: j["animations"][0]["samplers"][0].update(input=999))

    def image(j):
        j["images"] = [{"bufferView": 999, "mimeType": "image/png"}]
        j["textures"] = [{"source": 0, "sampler": 999}]
        j["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]
        j["meshes"][0]["primitives"][0]["material"] = 0

    mutate(plain, "index-image-bufferview", image)

    def skin(j):
        j["skins"] = [{"joints": [999], "inverseBindMatrices": 999}]
        j["nodes"][0]["skin"] = 0

    mutate(plain, "index-skin", skin)

    # Sizes claimed far beyond the file (item 3).
    mutate(plain, "size-accessor-count-2p28", lambda j: j["accessors"][2].update(count=2**28))
    mutate(plain, "size-bufferview-length",
           lambda j: j["bufferViews"][2].update(byteLength=2**31, byteOffset=2**31))
    mutate(plain, "size-buffer-bytelength", lambda j: j["buffers"][0].update(byteLength=2**40))

    def many_targets(j):
        p = j["meshes"][0]["primitives"][0]
        p["targets"] = [{"POSITION": 2}] * 100000
        j["meshes"][0].pop("weights", None)
        j["meshes"][0].pop("extras", None)

    mutate(plain, "size-100k-targets-one-accessor", many_targets)

    # Silently accepted before (item 6).
    mutate(compressed, "accept-extension-not-object",
           lambda j: j["meshes"][0]["primitives"][0]["extensions"].update(
               {"EXT_hdmc_morph_compression": 5}))
    mutate(compressed, "accept-extension-bufferview-999",
           lambda j: j["meshes"][0]["primitives"][0]["extensions"].update(
               {"EXT_hdmc_morph_compression": {"bufferView": 999}}))
    mutate(plain, "accept-target-position-string",
           lambda j: j["meshes"][0]["primitives"][0]["targets"][0].update(POSITION="x"))

    # Found by fuzz_gltf_read and fuzz_gltf_encode: a channel without target.node (optional in
    # glTF) made decode and encode write "animations": null, which info then refuses.
    mutate(plain, "accept-channel-without-node",
           lambda j: j["animations"][0]["channels"][0]["target"].pop("node"))

    def color(j):
        j["accessors"].append({"bufferView": 0, "componentType": 5126, "count": 2, "type": "VEC3"})
        j["meshes"][0]["primitives"][0]["attributes"]["COLOR_0"] = len(j["accessors"]) - 1

    mutate(plain, "accept-color-count-mismatch", color)

    # Deep nesting (items 2 and 3), as text: json.dumps itself would recurse too deep.
    text = json.dumps(plain)
    head = text[:-1] + ', "extras": '
    v["deep-30000-arrays"] = head + "[" * 30000 + "]" * 30000 + "}"
    v["deep-10000-objects"] = head + '{"a":' * 10000 + "1" + "}" * 10000 + "}"
    v["deep-300-in-asset-extras"] = text.replace(
        '"asset": {', '"asset": {"extras": ' + "[" * 300 + "]" * 300 + ", ", 1)
    return v


# fuzz_gltf_encode picks its path by the input's size ((size >> 1) % 5, fuzz_gltf_encode.cpp's
# Base) and fuzz_obj by size % 3 == 0 (compare-iframe, at 1 + (size / 3) % 30 Draco bits):
# trailing white space steers a seed.
GLTF_PATHS = {"draco-base": 2, "no-meshopt": 3, "compare-iframe": 4}


def steer_gltf(text, path):
    while (len(text.encode()) >> 1) % 5 != GLTF_PATHS[path]:
        text += " "
    return text


def steer_obj_compare(text, bits=None):
    n = lambda: len(text.encode())
    while n() % 3 != 0 or (bits and 1 + (n() // 3) % 30 != bits):
        text += "\n"
    return text


def draco_variants(plain):
    """Meshes libdraco's encoder cannot code (it crashed on the first): name -> document."""
    head, data = plain["buffers"][0]["uri"].split(",", 1)
    buf = bytes(base64.b64decode(data))

    def doc(move, extra=None):
        j, b = copy.deepcopy(plain), bytearray(buf)
        a = j["accessors"][0]
        off = j["bufferViews"][a["bufferView"]].get("byteOffset", 0) + a.get("byteOffset", 0)
        vs = [move(i, list(struct.unpack_from("<3f", b, off + 12 * i))) for i in range(a["count"])]
        for i, v in enumerate(vs):
            struct.pack_into("<3f", b, off + 12 * i, *v)
        a["min"] = [min(v[c] for v in vs) for c in range(3)]
        a["max"] = [max(v[c] for v in vs) for c in range(3)]
        if extra:
            extra(j, b, a["count"])
        j["buffers"][0] = {"uri": head + "," + base64.b64encode(bytes(b)).decode(),
                           "byteLength": len(b)}
        return j

    def attribute(semantic, comps, value):
        def add(j, b, n):
            vals = [value(i) for i in range(n)]
            j["bufferViews"].append({"buffer": 0, "byteOffset": len(b), "byteLength": 4 * comps * n})
            for v in vals:
                b.extend(struct.pack("<%df" % comps, *v))
            j["accessors"].append({"bufferView": len(j["bufferViews"]) - 1, "componentType": 5126,
                                   "count": n, "type": "VEC%d" % comps,
                                   "min": [min(v[c] for v in vals) for c in range(comps)],
                                   "max": [max(v[c] for v in vals) for c in range(comps)]})
            j["meshes"][0]["primitives"][0]["attributes"][semantic] = len(j["accessors"]) - 1
        return add

    h = 1.71e38  # finite; the range of -h .. h overflows float
    spread = lambda i, v: [(-h if i % 2 else h), v[1], v[2]] if i < 2 else v
    normal = attribute("NORMAL", 3, lambda i: [0.0, 1.0, 0.0])
    v = {}
    for path in GLTF_PATHS:
        v["draco-range-overflow-" + path] = (doc(spread, normal), path)
    v["draco-uv-overflow-no-meshopt"] = (
        doc(lambda i, p: p, attribute("TEXCOORD_0", 2, lambda i: [(-h if i % 2 else h), 0.5])),
        "no-meshopt")
    v["draco-tiny-range-draco-base"] = (doc(lambda i, p: [c * 1e-39 for c in p]), "draco-base")
    return v


def glb(json_text, bin_bytes):
    js = json_text.encode()
    js += b" " * (-len(js) % 4)
    chunks = struct.pack("<II", len(js), 0x4E4F534A) + js
    if bin_bytes is not None:
        bin_bytes += b"\0" * (-len(bin_bytes) % 4)
        chunks += struct.pack("<II", len(bin_bytes), 0x004E4942) + bin_bytes
    return struct.pack("<III", 0x46546C67, 2, 12 + len(chunks)) + chunks


def read_glb(data):
    length = struct.unpack_from("<I", data, 8)[0]
    pos, js, bn = 12, None, None
    while pos + 8 <= length:
        n, t = struct.unpack_from("<II", data, pos)
        if t == 0x4E4F534A and js is None:
            js = data[pos + 8:pos + 8 + n]
        elif t == 0x004E4942 and bn is None:
            bn = data[pos + 8:pos + 8 + n]
        pos += 8 + n
    return json.loads(js), bn


COMPONENTS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
BYTES = {5120: 1, 5121: 1, 5122: 2, 5123: 2, 5125: 4, 5126: 4}


def shrink(j, bn, keep=4):
    """Cuts every accessor to `keep` elements and repacks the bufferViews they use: the
    document's structure survives, its data does not need to make sense."""
    views = j.get("bufferViews", [])
    need = [0] * len(views)
    for a in j.get("accessors", []):
        a["count"] = min(a.get("count", 0), keep)
        for k in ("min", "max"):
            a.pop(k, None)
        size = COMPONENTS.get(a.get("type"), 1) * BYTES.get(a.get("componentType"), 4)
        if "bufferView" in a:
            bv = a["bufferView"]
            stride = views[bv].get("byteStride", size)
            need[bv] = max(need[bv], a.get("byteOffset", 0) + stride * max(a["count"] - 1, 0) + size)
        if "sparse" in a:
            a["sparse"]["count"] = min(a["sparse"]["count"], a["count"], 2)
            for part, width in (("indices", BYTES.get(a["sparse"]["indices"].get("componentType"), 4)),
                                ("values", size)):
                bv = a["sparse"][part]["bufferView"]
                need[bv] = max(need[bv], a["sparse"][part].get("byteOffset", 0) + width * a["sparse"]["count"])
    for im in j.get("images", []):
        if "bufferView" in im:
            need[im["bufferView"]] = max(need[im["bufferView"]], 16)
    out = bytearray()
    for i, v in enumerate(views):
        start = v.get("byteOffset", 0)
        take = min(need[i], v["byteLength"])
        out += bytes(-len(out) % 4)
        v["byteOffset"] = len(out)
        v["byteLength"] = take
        v["buffer"] = 0
        out += bn[start:start + take]
    # Counts of weights/targets must agree with the cut sampler outputs only loosely; the point
    # is reaching the code, not a valid animation.
    j["buffers"] = [{"byteLength": len(out)}]
    return bytes(out)


def main():
    out, plain_path, comp_path, shared = sys.argv[1:5]
    plain = json.load(open(plain_path))
    compressed = json.load(open(comp_path))
    for name, doc in gltf_variants(plain, compressed).items():
        write(os.path.join(out, "regress-gltf", name + ".gltf"),
              doc if isinstance(doc, str) else json.dumps(doc))

    for name, (doc, path) in draco_variants(plain).items():
        write(os.path.join(out, "regress-gltf", name + ".gltf"), steer_gltf(json.dumps(doc), path))

    if os.path.isdir(shared):
        for f in sorted(os.listdir(shared)):
            if not f.endswith(".glb"):
                continue
            j, bn = read_glb(open(os.path.join(shared, f), "rb").read())
            bn = shrink(j, bn, keep=4 if len(j.get("animations", [])) < 2 else 1)
            data = glb(json.dumps(j, separators=(",", ":")), bn)
            # RobotExpressive's JSON alone is over -max_len: its later animations go first.
            while len(data) > 64 * 1024 and j.get("animations"):
                j["animations"].pop()
                data = glb(json.dumps(j, separators=(",", ":")), bn)
            if len(data) <= 64 * 1024:
                write(os.path.join(out, "gltf", "shrunk-" + f), data)
            else:
                print("hostile.py: %s still over 64 KB when shrunk, not a seed" % f)
    else:
        print("hostile.py: %s absent, no seeds from the shared assets" % shared)

    o = os.path.join(out, "obj")
    write(os.path.join(o, "quads-vt-vn"),
          "# comment\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n"
          "f 1/1/1 2/1/1 3/1/1 4/1/1\n\0v 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\nf -4 -3 -2 -1\n")
    write(os.path.join(o, "tabs-crlf"), "v\t0 0 0\r\nv\t1e3 0 0\r\nv\t0 -1e-3 0\r\nf\t1 2 3\r\n\0"
          "v\t0 0 0\r\nv\t1e3 0 1\r\nv\t0 -1e-3 0\r\nf\t1 2 3\r\n")
    r = os.path.join(out, "regress-obj")
    write(os.path.join(r, "bom"), "\ufeffv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n\0"
          "\ufeffv 0 0 0\nv 1 0 0\nv 0 1 1\nf 1 2 3\n")
    write(os.path.join(r, "no-faces"), "v 0 0 0\nv 1 0 0\n\0v 0 0 1\nv 1 0 1\n")
    write(os.path.join(r, "face-index-range"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 2147483648\n")
    write(os.path.join(r, "huge-coordinates"), "v 3e38 -3e38 0\nv 1 0 0\nv 0 1e-38 0\nf 1 2 3\n\0"
          "v -3e38 3e38 0\nv 1 0 0\nv 0 1e-45 0\nf 1 2 3\n")
    write(os.path.join(r, "same-point"), "v 1 1 1\nv 1 1 1\nv 1 1 1\nf 1 2 3\nf 1 1 1\n\0"
          "v 1 1 1\nv 1 1 1\nv 1 1 1\nf 1 2 3\nf 1 1 1\n")
    write(os.path.join(r, "draco-range-overflow-compare-iframe"), steer_obj_compare(
        "v -1.71e38 0 0\nv 1.71e38 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 3 4\nf 2 4 3\n"))
    # Draco's histogram of 4 * 2^30 bytes: beyond fuzz_obj's 64 MB budget (it took 3.3 GB).
    write(os.path.join(r, "draco-30-bits-compare-iframe"), steer_obj_compare(
        "v 0.3 -1 0\nv -0.15 -1 0.26\nv -0.15 -1 -0.26\nv 0.3 1 0\nv -0.15 1 0.26\n"
        "v -0.15 1 -0.26\nv 0 -1 0\nv 0 1 0\nf 1 2 3\nf 2 4 5\nf 2 5 3\nf 3 5 6\nf 3 6 1\n"
        "f 1 6 4\nf 8 1 2\nf 8 5 4\nf 7 2 3\nf 8 6 5\nf 7 3 1\nf 8 4 6\n", bits=30))
    n = 20000  # a fan of n-2 triangles round vertex 1: high valence for the best-mode predictor
    fan = "".join("v %d %d 0\n" % (i % 101, i // 101) for i in range(n)) + \
        "f " + " ".join(str(i + 1) for i in range(n)) + "\n"
    write(os.path.join(r, "fan-20000"), fan + "\0" + fan.replace(" 0\n", " 1\n"))
    big = 200000  # one face line of 200 k vertices: read only (beyond fuzz_obj's encode cap)
    line = "".join("v %d 0 0\n" % i for i in range(big)) + "f " + " ".join(
        str(i + 1) for i in range(big)) + "\n"
    write(os.path.join(r, "face-line-200k"), line)


main()
