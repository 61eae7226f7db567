#!/usr/bin/env python3
"""Builds the HDMC conformance suite (tests/conformance): streams, damaged streams, manifest.

    tools/conformance/make_suite.py HDMC [--suite DIR] [--force]

HDMC is the hdmc binary (e.g. build/hdmc). The streams are written by its encoder from small
synthetic sequences (the built-in sample, and made-up ones below); nothing comes from real
data. The digests in the manifest are computed from libhdmc's decode (hdmc conformance
--write-outputs) with Python's hashlib, and the header fields and packet census are read from
the stream bytes here, so nothing in the manifest is typed in.

The suite is frozen once committed, like tests/golden: an entry that already exists keeps its
stream, and the run fails if the encoder no longer reproduces that stream byte for byte, or if
the decoder's digests of it changed. New rows (a new format version) are added by editing
PAPER / BEST / PAPER_VERSIONS below and running the script once. --force rewrites everything
(only for a deliberate change, never to make a failing decoder pass).
"""

import argparse
import hashlib
import json
import os
import random
import shutil
import struct
import subprocess
import sys
import tempfile
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))

STRUCTURES = ["ipp", "ibp", "ltr", "hmocc", "base"]
FLAG_NAMES = ["first_order", "k_from_values", "bipred_distance", "separate_remainder",
              "context_coding", "parallelograms"]
CONNECTIVITY = {0: "delta", 1: "raw", 2: "traversal"}

def idct_tolerance(frames, vertices, frame_count):
    """One max |difference| for a whole stream by the draft rule of docs/FORMAT.md 5.5 for
    version 4 (check it against the final text): 2^-23 A + 2 (N + 16) 2^-53 R + 2^-149, with A
    the largest |output| and R the largest per-frame Euclidean norm of the reconstruction,
    taken here from the float32 output with a margin for its rounding (2^-20 relative)."""
    n = 3 * vertices
    values = struct.unpack("<%df" % (n * frame_count), frames)
    a = max(abs(x) for x in values)
    r = max(sum(x * x for x in values[f * n:(f + 1) * n]) ** 0.5 for f in range(frame_count))
    return 2.0 ** -23 * a + 2 * (n + 16) * 2.0 ** -53 * r * (1 + 2.0 ** -20) + 2.0 ** -149


# How each paper-mode version's float32 output is compared. Version 1 is exactly what libhdmc
# computes (issue #14 point 3: it is implementation-sensitive). A version whose float output may
# differ between conforming implementations gets "tolerance" (a number, or a function of the
# reference frames, V and F): its reference frames go to reference/NAME.f32 and a decoder passes
# within that max |difference|. Every PAPER row is written once per version here, as
# v<N>-paper-*, and tests/golden/v<N>-*.hdmc gets the same comparison.
#
# Once the encoder writes more than one paper-mode version it must take PAPER_VERSION_OPTION
# (found in `hdmc encode --help`), and every paper row is encoded with it; without the option,
# only version 1 can be written (the encoder's only paper-mode version then). To add version 4,
# uncomment its line and run the script.
PAPER_VERSION_OPTION = "--paper-version"
PAPER_VERSIONS = {
    1: {"compare": "sha256"},
    4: {"compare": "tolerance", "tolerance": idct_tolerance},
}
BEST_COMPARE = {"compare": "sha256"}

NO_TOOLS = ["--no-traversal", "--no-contexts", "--no-parallelograms"]
TOOL_OPTIONS = {"traversal": "--no-traversal", "contexts": "--no-contexts",
                "parallelograms": "--no-parallelograms"}


def tools_off(*keep):
    return [o for t, o in TOOL_OPTIONS.items() if t not in keep]


# Paper-mode rows: (name, input, encode options). Written once per PAPER_VERSIONS entry as
# v<version>-paper-<name>. The tube rows at step 0.01 repeat the goldens' configurations with
# other flag combinations; "points" has no triangles (T = 0, as in glTF); "jumps" provokes
# all-zero and raw packets; "long" lets first-order LTR/STR accumulate (issue #14 point 3).
PAPER = [
    ("ipp-separate", "tube", ["--structure", "ipp", "--separate-remainder"]),
    ("ibp3-distance-first-order", "tube",
     ["--structure", "ibp", "--b", "3", "--bipred", "distance", "--predictor", "first"]),
    ("ltr1", "tube", ["--structure", "ltr", "--ltr-period", "1"]),
    ("hmocc-separate-k-indices", "tube",
     ["--structure", "hmocc", "--separate-remainder", "--k-source", "indices"]),
    ("base-first-order", "tube", ["--structure", "base", "--predictor", "first"]),
    ("points-ipp", "points", ["--structure", "ipp"]),
    ("points-ibp2", "points", ["--structure", "ibp", "--b", "2"]),
    ("points-ltr4-first-order", "points",
     ["--structure", "ltr", "--ltr-period", "4", "--predictor", "first"]),
    ("points-hmocc", "points", ["--structure", "hmocc"]),
    ("points-base", "points", ["--structure", "base"]),
    ("long-ipp-first-order", "long", ["--structure", "ipp", "--predictor", "first"]),
    ("long-ltr8-first-order", "long",
     ["--structure", "ltr", "--ltr-period", "8", "--predictor", "first"]),
    ("jumps-ipp", "jumps", ["--structure", "ipp", "--step", "1e-6", "--k-source", "indices"]),
    ("jumps-ibp", "jumps", ["--structure", "ibp", "--step", "1e-6", "--k-source", "indices"]),
    ("jumps-hmocc", "jumps", ["--structure", "hmocc", "--step", "1e-6", "--k-source", "indices"]),
    ("jumps-hmocc-separate", "jumps",
     ["--structure", "hmocc", "--step", "1e-6", "--k-source", "indices", "--separate-remainder"]),
    ("jumps-base-k-values", "jumps", ["--structure", "base", "--step", "1e-6"]),
    ("messy-ipp", "messy", ["--structure", "ipp"]),
    ("carry-hmocc", "carry", ["--structure", "hmocc", "--step", "1e-6", "--k-source", "indices"]),
    ("carry-hmocc-separate", "carry",
     ["--structure", "hmocc", "--step", "1e-6", "--k-source", "indices", "--separate-remainder"]),
]

# Best-mode rows: (name, input, encode options), written as given (the version follows from the
# tools: version 2 without any, else 3).
BEST = [
    ("v2-best-base", "tube", ["--structure", "base"] + NO_TOOLS),
    ("v2-best-ibp2-distance-first-order", "tube",
     ["--structure", "ibp", "--b", "2", "--bipred", "distance", "--predictor", "first"] + NO_TOOLS),
    ("v2-best-ltr3-first-order-separate", "tube",
     ["--structure", "ltr", "--ltr-period", "3", "--predictor", "first", "--separate-remainder"]
     + NO_TOOLS),
    ("v2-best-ipp-k-indices", "tube", ["--structure", "ipp", "--k-source", "indices"] + NO_TOOLS),
    ("v2-best-jumps-ipp", "jumps",
     ["--structure", "ipp", "--step", "1e-6", "--k-source", "indices"] + NO_TOOLS),
    ("v2-best-jumps-hmocc", "jumps",
     ["--structure", "hmocc", "--step", "1e-6", "--k-source", "indices"] + NO_TOOLS),
    ("v2-best-messy-ipp", "messy", ["--structure", "ipp"] + NO_TOOLS),
    ("v2-best-carry-hmocc", "carry",
     ["--structure", "hmocc", "--step", "1e-6", "--k-source", "indices"] + NO_TOOLS),
    # Every combination of the three version-3 tools (none of them is version 2, above).
    ("v3-best-ipp-traversal", "tube", ["--structure", "ipp"] + tools_off("traversal")),
    ("v3-best-ipp-contexts", "tube", ["--structure", "ipp"] + tools_off("contexts")),
    ("v3-best-ipp-parallelograms", "tube", ["--structure", "ipp"] + tools_off("parallelograms")),
    ("v3-best-ipp-traversal-contexts", "tube",
     ["--structure", "ipp"] + tools_off("traversal", "contexts")),
    ("v3-best-ipp-traversal-parallelograms", "tube",
     ["--structure", "ipp"] + tools_off("traversal", "parallelograms")),
    ("v3-best-ipp-contexts-parallelograms", "tube",
     ["--structure", "ipp"] + tools_off("contexts", "parallelograms")),
    ("v3-best-ipp-all", "tube", ["--structure", "ipp"]),
    ("v3-best-ibp1-all", "tube", ["--structure", "ibp"]),
    ("v3-best-ibp3-step-code-7", "tube", ["--structure", "ibp", "--b", "3", "--b-step-code", "7"]),
    ("v3-best-ibp2-distance-step-code-0", "tube",
     ["--structure", "ibp", "--b", "2", "--bipred", "distance", "--b-step-code", "0"]),
    ("v3-best-ltr4-first-order", "tube",
     ["--structure", "ltr", "--ltr-period", "4", "--predictor", "first"]),
    ("v3-best-hmocc-all", "tube", ["--structure", "hmocc"]),
    ("v3-best-base-all", "tube", ["--structure", "base"]),
    ("v3-best-ibp2-parallelograms-no-contexts", "tube",
     ["--structure", "ibp", "--b", "2"] + tools_off("traversal", "parallelograms")),
    ("v3-best-long-ltr8-first-order", "long",
     ["--structure", "ltr", "--ltr-period", "8", "--predictor", "first"]),
    ("v3-best-jumps-ipp", "jumps", ["--structure", "ipp", "--step", "1e-6"]),
    ("v3-best-jumps-ibp", "jumps", ["--structure", "ibp", "--step", "1e-6"]),
    ("v3-best-jumps-hmocc-contexts", "jumps",
     ["--structure", "hmocc", "--step", "1e-6"] + tools_off("contexts")),
    ("v3-best-messy-all", "messy", ["--structure", "ipp"]),
    ("v3-best-messy-ibp-traversal", "messy", ["--structure", "ibp"] + tools_off("traversal")),
    ("v3-best-messy-parallelograms", "messy",
     ["--structure", "ipp"] + tools_off("traversal", "parallelograms")),
]

DEFAULT_STEP = ["--step", "0.01"]  # rows without their own --step (the goldens' step)


# ---------------------------------------------------------------------------------------------
# Inputs: OBJ sequences, small enough that the whole suite stays far below 1 MB.

def write_obj(path, frames, faces):
    os.makedirs(path, exist_ok=True)
    for i, frame in enumerate(frames):
        with open(os.path.join(path, "%d.obj" % (i + 1)), "w") as f:
            for p in frame:
                f.write("v %.9g %.9g %.9g\n" % tuple(p))
            for t in faces:
                f.write("f %d %d %d\n" % (t[0] + 1, t[1] + 1, t[2] + 1))


def read_obj_dir(path):
    frames, faces = [], []
    names = sorted((n for n in os.listdir(path) if n.endswith(".obj")), key=lambda n: int(n[:-4]))
    for k, n in enumerate(names):
        verts = []
        for line in open(os.path.join(path, n)):
            w = line.split()
            if w and w[0] == "v":
                verts.append([float(x) for x in w[1:4]])
            elif w and w[0] == "f" and k == 0:
                faces.append([int(x) - 1 for x in w[1:4]])
        frames.append(verts)
    return frames, faces


def make_inputs(hdmc, tmp):
    inputs = {}

    def sample(name, frames):
        d = os.path.join(tmp, name)
        run([hdmc, "sample", d, "--frames", str(frames), "--rings", "4", "--segments", "6",
             "--json"])
        inputs[name] = d

    sample("tube", 12)  # the goldens' sequence: 26 vertices, 48 triangles
    sample("long", 60)
    tube_frames, tube_faces = read_obj_dir(inputs["tube"])

    inputs["points"] = os.path.join(tmp, "points")
    write_obj(inputs["points"], tube_frames, [])

    # All-zero frames, huge jumps after them (k = 0 from an all-zero reference: the raw body
    # wins), a near-copy and exact repeats: every packet kind, and HMOCC's carried models
    # through raw and all-zero packets.
    rng = random.Random(14)
    v = len(tube_frames[0])

    def near(frame, r):
        return [[x + rng.uniform(-r, r) for x in p] for p in frame]

    zero = [[0.0, 0.0, 0.0] for _ in range(v)]
    a = near(zero, 1000)
    a1 = near(a, 1)
    b = near(a1, 700)
    c = near(b, 700)
    inputs["jumps"] = os.path.join(tmp, "jumps")
    write_obj(inputs["jumps"], [zero, zero, zero, a, a1, a1, b, b, c, zero, zero, a], tube_faces)

    # HMOCC carries its models from packet to packet, but raw and all-zero packets leave them
    # untouched (issue #14 point 5): coded packets before and after each kind.
    frames = [near(zero, 1000)]
    for kind in "czrczzrc":
        frames.append(frames[-1] if kind == "z" else near(frames[-1], 700))
    inputs["carry"] = os.path.join(tmp, "carry")
    write_obj(inputs["carry"], frames, tube_faces)

    # The tube plus what real meshes hold: a second component (a second traversal seed), a
    # vertex in no triangle, a degenerate triangle, a repeated one, one of opposite orientation
    # and a non-manifold edge (three triangles on it).
    extra = [[2.0, 0.0, 0.0], [2.5, 0.0, 0.0], [2.0, 0.5, 0.0], [2.0, 0.0, 0.5],
             [2.5, 0.5, 0.5], [9.0, 9.0, 9.0]]
    messy_frames = []
    for k, frame in enumerate(tube_frames):
        wobble = 0.05 * k
        messy_frames.append(frame + [[x + wobble * (i % 3), y, z - wobble]
                                     for i, (x, y, z) in enumerate(extra)])
    n = v
    messy_faces = tube_faces + [
        [n, n + 1, n + 2], [n, n + 1, n + 3], [n + 1, n, n + 4],  # edge (n, n+1) three times
        [n + 2, n + 3, n + 4],
        [n, n, n + 2],  # degenerate
        tube_faces[5], tube_faces[5],  # repeated
        [tube_faces[9][0], tube_faces[9][2], tube_faces[9][1]],  # opposite orientation
    ]  # n + 5 is in no triangle
    inputs["messy"] = os.path.join(tmp, "messy")
    write_obj(inputs["messy"], messy_frames, messy_faces)
    return inputs, {"tube": tube_faces, "messy": messy_faces}


# ---------------------------------------------------------------------------------------------
# Stream bytes: header fields, the packet census, and damage.

def varint(b, i):
    v = s = 0
    while True:
        x = b[i]
        v |= (x & 127) << s
        s += 7
        i += 1
        if x < 128:
            return v, i


def encode_varint(v):
    out = bytearray()
    while True:
        x = v & 127
        v >>= 7
        out.append(x | (128 if v else 0))
        if not v:
            return bytes(out)


def parse(b):
    """Header fields, the connectivity block and the packets (type, index, refs, flags byte)."""
    h = {
        "version": b[4], "mode_byte": b[5], "structure_byte": b[6], "flags_byte": b[7],
        "vertices": struct.unpack_from("<I", b, 8)[0],
        "frames": struct.unpack_from("<I", b, 12)[0],
        "triangles": struct.unpack_from("<I", b, 16)[0],
        "step": struct.unpack_from("<d", b, 20)[0],
        "b_frames": struct.unpack_from("<I", b, 28)[0],
        "ltr_period": struct.unpack_from("<I", b, 32)[0],
    }
    size, i = varint(b, 40)
    h["connectivity_start"], h["connectivity_payload"] = 40, i
    h["connectivity_method"] = b[i] if size else None
    i += size + 4
    h["connectivity_end"] = i
    packets = []
    while i < len(b):
        start = i
        t = b[i]
        i += 1
        refs = []
        index, i = varint(b, i)
        for _ in range(t >> 4):
            r, i = varint(b, i)
            refs.append(r)
        size, i = varint(b, i)
        flags = b[i]
        i += size + 4
        packets.append({"start": start, "end": i, "type": t & 15, "index": index, "refs": refs,
                        "flags": flags})
    h["packets"] = packets
    return h


def describe(b):
    h = parse(b)
    best = h["mode_byte"] == 1
    flags = [FLAG_NAMES[k] for k in range(6) if h["flags_byte"] >> k & 1]
    census = {"coded": 0, "raw": 0, "all_zero": 0}
    step_codes = set()
    for p in h["packets"]:
        f = p["flags"]
        census["all_zero" if not f & 1 else ("raw" if f & 2 else "coded")] += 1
        if "context_coding" in flags:
            step_codes.add(f >> 2)
    tools = []
    if h["connectivity_method"] == 2:
        tools.append("traversal")
    if "context_coding" in flags:
        tools.append("contexts")
    if "parallelograms" in flags:
        tools.append("parallelograms")
    d = {
        "version": h["version"],
        "mode": "best" if best else "paper",
        "structure": STRUCTURES[h["structure_byte"]],
        "flags": flags,
        "flags_byte": h["flags_byte"],
        "best_tools": tools,
        "b_frames": h["b_frames"],
        "ltr_period": h["ltr_period"],
        "step": h["step"],
        "vertices": h["vertices"],
        "frames": h["frames"],
        "triangles": h["triangles"],
        "connectivity": CONNECTIVITY.get(h["connectivity_method"], "none")
        if h["triangles"] else "none",
        "packets": census,
        "bytes": len(b),
    }
    if step_codes:
        d["step_codes"] = sorted(step_codes)
    return d


def fix_header_crc(b):
    b[36:40] = struct.pack("<I", zlib.crc32(bytes(b[:36])))


def fix_packet_crc(b, p):
    b[p["end"] - 4:p["end"]] = struct.pack("<I", zlib.crc32(bytes(b[p["start"]:p["end"] - 4])))


def with_raw_connectivity(stream, faces):
    """The stream with its connectivity block replaced by method 1 (raw u32 indices) of the
    input's triangles. A decoder must read method 1 in every version; the encoder only writes
    it when it is smaller, which no sequence of this size provokes (the delta coder's models
    adapt: it takes far fewer than 12 bytes a triangle until V is near 2^20)."""
    h = parse(stream)
    payload = bytes([1]) + b"".join(struct.pack("<III", *t) for t in faces)
    block = encode_varint(len(payload)) + payload + struct.pack("<I", zlib.crc32(payload))
    return bytes(stream[:40]) + block + bytes(stream[h["connectivity_end"]:])


# Damaged streams: (name, base entry, what is done, the error a decoder must report). Each has
# exactly one defect (CRCs repaired after a field edit), so the code does not depend on the
# order in which a decoder checks things.
def damage(kind, b):
    b = bytearray(b)
    h = parse(b)
    last = h["packets"][-1]
    if kind == "bad-magic":
        b[0] = ord("X")
    elif kind == "version-0":
        b[4] = 0
        fix_header_crc(b)
    elif kind == "unknown-version":
        b[4] = 200
        fix_header_crc(b)
    elif kind == "unknown-mode":
        b[5] = 2
        fix_header_crc(b)
    elif kind == "best-mode-in-v1":
        b[5] = 1
        fix_header_crc(b)
    elif kind == "unknown-structure":
        b[6] = 5
        fix_header_crc(b)
    elif kind == "unknown-flag":
        b[7] |= 0x40
        fix_header_crc(b)
    elif kind == "context-flag-outside-v3":
        b[7] |= 0x10
        fix_header_crc(b)
    elif kind == "step-zero":
        b[20:28] = struct.pack("<d", 0.0)
        fix_header_crc(b)
    elif kind == "vertex-limit":
        b[8:12] = struct.pack("<I", (1 << 24) + 1)
        fix_header_crc(b)
    elif kind == "too-many-frames":
        b[12:16] = struct.pack("<I", 1000)
        fix_header_crc(b)
    elif kind == "header-crc":
        b[36] ^= 1
    elif kind == "connectivity-crc":
        b[h["connectivity_end"] - 4] ^= 1
    elif kind == "packet-crc":
        b[-1] ^= 0x80
    elif kind == "truncated-header":
        b = b[:20]
    elif kind == "truncated-packet":
        b = b[:-3]
    elif kind == "trailing-byte":
        b += b"\0"
    elif kind == "missing-reference":
        # The second packet (a P frame referring to frame 0) moved before the I frame's.
        p0, p1 = h["packets"][0], h["packets"][1]
        b = b[:p0["start"]] + b[p1["start"]:p1["end"]] + b[p0["start"]:p0["end"]] + b[p1["end"]:]
    elif kind == "unknown-frame-type":
        b[last["start"]] = (b[last["start"]] & 0xf0) | 7
        fix_packet_crc(b, last)
    elif kind == "raw-connectivity-index":
        # The first raw index set to V: out of range.
        at = h["connectivity_payload"] + 1
        b[at:at + 4] = struct.pack("<I", h["vertices"])
        end = h["connectivity_end"]
        payload = bytes(b[h["connectivity_payload"]:end - 4])
        b[end - 4:end] = struct.pack("<I", zlib.crc32(payload))
    elif kind == "raw-connectivity-size":
        # One index too few in a raw block: its size must be exactly 1 + 12 T.
        start, end = h["connectivity_payload"], h["connectivity_end"]
        payload = bytes(b[start:end - 8])
        block = encode_varint(len(payload)) + payload + struct.pack("<I", zlib.crc32(payload))
        b = b[:40] + block + b[end:]
    else:
        raise ValueError(kind)
    return bytes(b)


DAMAGED = [
    ("bad-magic", "v1-paper-ipp-separate", "HDMC_ERROR_BAD_MAGIC"),
    ("version-0", "v1-paper-ipp-separate", "HDMC_ERROR_CORRUPT"),
    ("unknown-version", "v3-best-ipp-all", "HDMC_ERROR_UNSUPPORTED_VERSION"),
    ("unknown-mode", "v3-best-ipp-all", "HDMC_ERROR_CORRUPT"),
    ("best-mode-in-v1", "v1-paper-ipp-separate", "HDMC_ERROR_CORRUPT"),
    ("unknown-structure", "v1-paper-ipp-separate", "HDMC_ERROR_CORRUPT"),
    ("unknown-flag", "v3-best-ipp-all", "HDMC_ERROR_CORRUPT"),
    ("context-flag-outside-v3", "v2-best-base", "HDMC_ERROR_CORRUPT"),
    ("step-zero", "v1-paper-ipp-separate", "HDMC_ERROR_CORRUPT"),
    ("vertex-limit", "v1-paper-points-ipp", "HDMC_ERROR_LIMIT"),
    ("too-many-frames", "v1-paper-ipp-separate", "HDMC_ERROR_TRUNCATED"),
    ("header-crc", "v1-paper-ipp-separate", "HDMC_ERROR_CHECKSUM"),
    ("connectivity-crc", "v3-best-ipp-all", "HDMC_ERROR_CHECKSUM"),
    ("packet-crc", "v1-paper-ipp-separate", "HDMC_ERROR_CHECKSUM"),
    ("truncated-header", "v1-paper-ipp-separate", "HDMC_ERROR_TRUNCATED"),
    ("truncated-packet", "v3-best-ipp-all", "HDMC_ERROR_TRUNCATED"),
    ("trailing-byte", "v1-paper-ipp-separate", "HDMC_ERROR_TRAILING_DATA"),
    ("missing-reference", "v1-paper-ipp-separate", "HDMC_ERROR_MISSING_REFERENCE"),
    ("unknown-frame-type", "v3-best-ipp-all", "HDMC_ERROR_CORRUPT"),
    ("raw-connectivity-index", "v1-paper-ipp-raw-connectivity", "HDMC_ERROR_CORRUPT"),
    ("raw-connectivity-size", "v3-best-ipp-raw-connectivity", "HDMC_ERROR_CORRUPT"),
]

# Raw-connectivity streams: (name, base entry, input whose triangles it gets).
RAW_CONNECTIVITY = [
    ("v1-paper-ipp-raw-connectivity", "v1-paper-ipp-separate", "tube"),
    ("v2-best-base-raw-connectivity", "v2-best-base", "tube"),
    ("v3-best-ipp-raw-connectivity", "v3-best-ipp-all", "tube"),
    ("v3-best-messy-raw-connectivity", "v3-best-messy-all", "messy"),
]


# ---------------------------------------------------------------------------------------------

def run(cmd, **kw):
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)
    if r.returncode != 0:
        sys.exit("make_suite: %s failed (%d): %s" % (" ".join(cmd), r.returncode,
                                                      r.stderr.strip()))
    return r.stdout


def sha256_file(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[1])
    ap.add_argument("hdmc", help="the hdmc binary")
    ap.add_argument("--suite", default=os.path.join(ROOT, "tests", "conformance"))
    ap.add_argument("--force", action="store_true",
                    help="rewrite existing streams and digests (a deliberate format change only)")
    args = ap.parse_args()
    hdmc = os.path.abspath(args.hdmc)
    suite = os.path.abspath(args.suite)
    streams_dir = os.path.join(suite, "streams")
    reference_dir = os.path.join(suite, "reference")
    os.makedirs(streams_dir, exist_ok=True)
    manifest_path = os.path.join(suite, "manifest.json")
    old = {}
    if os.path.exists(manifest_path) and not args.force:
        old = {e["name"]: e for e in json.load(open(manifest_path))["entries"]}

    tmp = tempfile.mkdtemp(prefix="hdmc-conformance-")
    problems = []
    try:
        inputs, faces = make_inputs(hdmc, tmp)
        entries = []  # dicts: name, file (relative to the suite), and what is known so far
        fresh = {}    # name -> bytes this run produced

        def add(name, data, origin, compare):
            path = os.path.join(streams_dir, name + ".hdmc")
            rel = os.path.relpath(path, suite)
            if os.path.exists(path) and not args.force:
                kept = open(path, "rb").read()
                if kept != data:
                    problems.append("%s: the encoder no longer reproduces the committed stream"
                                    % rel)
            else:
                with open(path, "wb") as f:
                    f.write(data)
            fresh[name] = data
            entries.append({"name": name, "file": rel, "origin": origin, **compare})

        # Goldens, referenced where they are.
        golden_dir = os.path.join(ROOT, "tests", "golden")
        for g in sorted(os.listdir(golden_dir)):
            if not g.endswith(".hdmc"):
                continue
            path = os.path.join(golden_dir, g)
            b = open(path, "rb").read()
            if b[5] == 0 and b[4] not in PAPER_VERSIONS:
                problems.append("tests/golden/%s: paper-mode version %d is not in PAPER_VERSIONS"
                                " (it says how that version's float output is compared)"
                                % (g, b[4]))
                continue
            compare = PAPER_VERSIONS[b[4]] if b[5] == 0 else BEST_COMPARE
            fresh["golden-" + g[:-5]] = b
            entries.append({"name": "golden-" + g[:-5], "file": os.path.relpath(path, suite),
                            "origin": "tests/golden (frozen by the unit tests)",
                            **dict(compare)})

        def encode(name, inp, opts, expect_version, compare):
            out = os.path.join(tmp, name + ".hdmc")
            if "--step" not in opts:
                opts = DEFAULT_STEP + opts
            run([hdmc, "encode", inputs[inp], out] + opts + ["--json"])
            data = open(out, "rb").read()
            if expect_version is not None and data[4] != expect_version:
                problems.append("%s: written as version %d, expected %d" % (name, data[4],
                                                                            expect_version))
            add(name, data, "hdmc encode <%s> %s" % (inp, " ".join(opts)),
                dict(compare))

        has_version_option = PAPER_VERSION_OPTION in run([hdmc, "encode", "--help"])
        for version, spec in PAPER_VERSIONS.items():
            if has_version_option:
                select = [PAPER_VERSION_OPTION, str(version)]
            elif version == 1:
                select = []
            else:
                problems.append("paper-mode version %d: hdmc encode has no %s"
                                % (version, PAPER_VERSION_OPTION))
                continue
            for name, inp, opts in PAPER:
                encode("v%d-paper-%s" % (version, name), inp, ["--mode", "paper"] + select + opts,
                       version, spec)
        for name, inp, opts in BEST:
            encode(name, inp, opts, int(name[1]), BEST_COMPARE)
        for name, base, inp in RAW_CONNECTIVITY:
            add(name, with_raw_connectivity(fresh[base], faces[inp]),
                "%s with a raw (method 1) connectivity block of the same triangles" % base,
                BEST_COMPARE if fresh[base][5] == 1 else
                PAPER_VERSIONS[fresh[base][4]])
        for kind, base, code in DAMAGED:
            add("damaged-" + kind, damage(kind, fresh[base]), "%s: %s" % (base, kind),
                {"expect": code})

        # libhdmc's outputs of every entry, from a manifest that lists only the files.
        skeleton = os.path.join(tmp, "skeleton")
        os.makedirs(skeleton)
        with open(os.path.join(skeleton, "manifest.json"), "w") as f:
            json.dump({"entries": [{"name": e["name"], "file": os.path.join(suite, e["file"])}
                                   for e in entries]}, f)
        outputs = os.path.join(tmp, "outputs")
        written = json.loads(run([hdmc, "conformance", skeleton, "--write-outputs", outputs,
                                  "--json"]))["entries"]
        results = {w["name"]: w["result"] for w in written}

        manifest_entries = []
        for e in entries:
            name = e["name"]
            result = results[name]
            expect = e.pop("expect", "ok")
            if result != expect:
                problems.append("%s: libhdmc reports %s, the generator expected %s"
                                % (name, result, expect))
                continue
            m = {"name": name, "file": e["file"], "expect": expect}
            if expect == "ok":
                m.update(describe(fresh[name]))
                m["frames_compare"] = e.get("compare", "sha256")
                f32 = os.path.join(outputs, name + ".f32")
                m["frames_sha256"] = sha256_file(f32)
                m["triangles_sha256"] = (sha256_file(os.path.join(outputs, name + ".tri"))
                                         if m["triangles"] else "none")
                f64 = os.path.join(outputs, name + ".f64")
                if os.path.exists(f64):  # coefficient-domain streams: exact binary64 frames
                    m["coefficients_sha256"] = sha256_file(f64)
                if m["frames_compare"] == "tolerance":
                    os.makedirs(reference_dir, exist_ok=True)
                    ref = os.path.join(reference_dir, name + ".f32")
                    shutil.copyfile(f32, ref)
                    m["frames_reference"] = os.path.relpath(ref, suite)
                    tolerance = e["tolerance"]
                    if callable(tolerance):
                        tolerance = tolerance(open(f32, "rb").read(), m["vertices"], m["frames"])
                    m["tolerance"] = tolerance
            m["origin"] = e["origin"]
            if name in old:
                for k in ("frames_sha256", "triangles_sha256", "coefficients_sha256", "expect"):
                    if k in old[name] and old[name].get(k) != m.get(k):
                        problems.append("%s: %s was %s, the decoder now gives %s"
                                        % (name, k, old[name].get(k), m.get(k)))
            manifest_entries.append(m)

        # The digests of the raw-connectivity streams' frames must not depend on how the
        # triangles were coded.
        by_name = {m["name"]: m for m in manifest_entries}
        for name, base, _ in RAW_CONNECTIVITY:
            if name in by_name and base in by_name and \
                    by_name[name]["frames_sha256"] != by_name[base]["frames_sha256"]:
                problems.append("%s: frames differ from %s's" % (name, base))

        if problems:
            sys.exit("make_suite: nothing written to the manifest:\n  " + "\n  ".join(problems))
        manifest = {
            "suite": "HDMC conformance suite (tests/conformance/README.md)",
            "hashing": "frames_sha256: SHA-256 of every decoded frame in display order, each "
                       "its vertices in order, each x y z as IEEE-754 binary32 little-endian "
                       "(F x V x 12 bytes). triangles_sha256: SHA-256 of the decoded triangle "
                       "list as the decoder returns it, 3 u32 little-endian per triangle "
                       "(T x 12 bytes), or \"none\" when T = 0. coefficients_sha256 (paper mode, "
                       "version 4): SHA-256 of the binary64 coefficient frames rec of "
                       "docs/FORMAT.md 5.5, little-endian, k ascending, display order "
                       "(F x V x 24 bytes), which must be bit-exact.",
            "entries": manifest_entries,
        }
        tmp_manifest = manifest_path + ".tmp"
        with open(tmp_manifest, "w") as f:
            json.dump(manifest, f, indent=1)
            f.write("\n")
        os.replace(tmp_manifest, manifest_path)
        known = {e["file"] for e in manifest_entries}
        for n in os.listdir(streams_dir):
            if os.path.join("streams", n) not in known:
                print("make_suite: note: %s is in no entry" % os.path.join(streams_dir, n))
        print("make_suite: %d entries (%d damaged) in %s" % (
            len(manifest_entries), sum(m["expect"] != "ok" for m in manifest_entries),
            manifest_path))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
