#!/usr/bin/env python3
"""Seeds whose buffer and image URIs name the neighbours fuzz_file.h plants beside each input
(a regular file, a subfolder, a FIFO, a symlink out of the folder) and ways out of the folder
(absolute paths, "..", percent-encoding), for fuzz_gltf_read and fuzz_gltf_encode; also the
regression inputs of the file-system layer, which tools/test.sh runs once each.
usage: uris.py OUT_DIR PLAIN.gltf   (writes OUT_DIR/gltf/uri-*.gltf, OUT_DIR/regress-gltf/uri-*)"""
import json
import os
import sys

out, plain = sys.argv[1], sys.argv[2]
base = json.load(open(plain))
uris = {
    "ext": ("nb-ext.bin", 4096),
    "sub": ("nb-sub/ext.bin", 4096),
    "sub-pct": ("nb-sub%2Fext.bin", 4096),
    "fifo": ("nb-fifo.bin", 4096),
    "symlink-out": ("nb-secret.bin", 4096),
    "absolute": ("/dev/shm/hdmc-fuzz-secret", 4096),
    "dotdot": ("../hdmc-fuzz-secret", 4096),
    "dotdot-pct": ("%2e%2e/hdmc-fuzz-secret", 4096),
    "folder": (".", 4096),
    "subfolder": ("nb-sub", 4096),
    "wrong-length": ("nb-ext.bin", 1000),
    "url": ("file:///dev/shm/hdmc-fuzz-secret", 4096),
}
for name, (uri, length) in uris.items():
    j = json.loads(json.dumps(base))
    j["buffers"].append({"uri": uri, "byteLength": length})
    b = len(j["buffers"]) - 1
    j["bufferViews"].append({"buffer": b, "byteLength": 64})
    # An accessor on the external view (read by nothing) and an image on it.
    j["accessors"].append({"bufferView": len(j["bufferViews"]) - 1, "componentType": 5126,
                           "count": 4, "type": "VEC4"})
    j["images"] = [{"bufferView": len(j["bufferViews"]) - 1, "mimeType": "image/png"},
                   {"uri": uri}]
    text = json.dumps(j, separators=(",", ":"))
    for folder in ("gltf", "regress-gltf"):
        with open(os.path.join(out, folder, "uri-" + name + ".gltf"), "w") as f:
            f.write(text)
