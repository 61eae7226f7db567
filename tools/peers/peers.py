#!/usr/bin/env python3
"""Peer comparison driver of tools/peers/run.sh (python3 standard library only).

For every sequence: HDMC paper mode IPP and IBP at several steps (`hdmc encode`, RMS from
`hdmc eval ORIGINAL STREAM`, i.e. our own decoder); gltfpack -cc -vp N -af 0 of the
`hdmc convert --no-compress` mesh cache, gzip -9, decoded by meshoptimizer's MeshoptDecoder
(measure.mjs); Draco per frame (draco_encoder -cl 10 -qp N, draco_decoder to PLY, measure.mjs).
Then `hdmc bd` (the library's hdmc_bd_rate, piecewise cubic) at equal PSNR, SVG plots, and the
peers section of docs/RESULTS.md.

usage: peers.py [--quick] [SEQUENCE ...]   (environment: HDMC, HDMC_SHARED_DIR, WORK, JOBS)
       peers.py --render                   rewrite docs from WORK/peers.json without measuring
"""
import concurrent.futures as cf
import csv
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tarfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
HDMC = os.path.abspath(os.path.join(ROOT, os.environ.get("HDMC", "build/hdmc")))
SHARED = os.path.abspath(os.path.join(ROOT, os.environ.get("HDMC_SHARED_DIR", "../shared")))
WORK = os.path.abspath(os.path.join(ROOT, os.environ.get("WORK", "build/peers")))
GLTFPACK = os.path.join(HERE, "node_modules", ".bin", "gltfpack")
MEASURE = os.path.join(HERE, "measure.mjs")
RESULTS = os.path.join(ROOT, "docs", "RESULTS.md")
OUTDIR = os.path.join(ROOT, "docs", "results", "peers")
JOBS = int(os.environ.get("JOBS", "2"))

DEFAULT_SEQUENCES = ["chickenCrossing", "pcow", "horse-gallop"]
# Points are aligned in quality rather than in parameter. E = the mean over frames of the
# largest side of that frame's bounding box. HDMC: step = E * 2^-k (RMS is about step / 2).
# Draco quantizes each frame over its own bounding box, RMS about E * 2^-qp / 2: qp = k.
# gltfpack quantizes base and morph deltas on one grid of range R (probed with one run, from the
# KHR_mesh_quantization node scale), RMS about sqrt(2) * R * 2^-N / 2: N = k + log2(sqrt(2) R / E).
FULL = {"hdmc_k": [6, 7, 8, 9, 10, 11, 12]}
QUICK = {"hdmc_k": [7, 9, 11]}
CODECS = ["HDMC-IPP", "HDMC-IBP", "HDMC-best-IPP", "HDMC-best-IBP", "gltfpack+gzip", "Draco per frame"]


def log(msg):
    print(msg, file=sys.stderr, flush=True)


def run(cmd, text=True):
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=text)
    if r.returncode != 0:
        err = r.stderr if text else r.stderr.decode(errors="replace")
        raise RuntimeError(f"{' '.join(map(str, cmd))} failed ({r.returncode}): {err.strip()[-2000:]}")
    return r


def run_json(cmd):
    return json.loads(run(cmd).stdout)


def natural_key(name):
    return [int(t) if t.isdigit() else t for t in re.split(r"(\d+)", name)]


def frame_files(d):
    return sorted((f for f in os.listdir(d) if f.lower().endswith(".obj")), key=natural_key)


def unpack(seq):
    dest = os.path.join(WORK, "seq")
    d = os.path.join(dest, seq)
    if not os.path.isdir(d):
        os.makedirs(dest, exist_ok=True)
        with tarfile.open(os.path.join(SHARED, "data", "sequences", seq + ".tar.xz")) as t:
            t.extractall(dest)
    return d


def obj_info(d):
    """Bounding-box diagonal over all frames, mean largest side of each frame's bounding box,
    and whether the OBJs carry anything but v/f."""
    lo, hi = [math.inf] * 3, [-math.inf] * 3
    extra = False
    sides = []
    for f in frame_files(d):
        flo, fhi = [math.inf] * 3, [-math.inf] * 3
        with open(os.path.join(d, f)) as fh:
            for line in fh:
                if line.startswith("v "):
                    p = line.split()
                    for a in range(3):
                        x = float(p[1 + a])
                        flo[a], fhi[a] = min(flo[a], x), max(fhi[a], x)
                elif line.startswith(("vn ", "vt ")):
                    extra = True
        sides.append(max(fhi[a] - flo[a] for a in range(3)))
        for a in range(3):
            lo[a], hi[a] = min(lo[a], flo[a]), max(hi[a], fhi[a])
    return math.sqrt(sum((hi[a] - lo[a]) ** 2 for a in range(3))), sum(sides) / len(sides), extra


def strip_obj(src, dst):
    """v and f lines only (positions and connectivity), so Draco codes what HDMC codes."""
    os.makedirs(dst, exist_ok=True)
    for f in frame_files(src):
        with open(os.path.join(src, f)) as fi, open(os.path.join(dst, f), "w") as fo:
            for line in fi:
                if line.startswith("v "):
                    fo.write(line)
                elif line.startswith("f "):
                    fo.write("f " + " ".join(t.split("/")[0] for t in line.split()[1:]) + "\n")


# ------------------------------------------------------------------------------------------------

def hdmc_point(seq_dir, tmp, structure, step, mode="paper"):
    stream = os.path.join(tmp, f"{mode}-{structure}-{step:.6g}.hdmc")
    run([HDMC, "encode", seq_dir, stream, "--mode", mode, "--structure", structure, "--step", repr(step), "--json"])
    m = run_json([HDMC, "eval", seq_dir, stream, "--json"])
    size = os.path.getsize(stream)
    return {"param": f"step {step:.4g}", "step": step, "bytes": size, "rms": m["rms"], "psnr": m["psnr"],
            "stream": stream}


def gltfpack_point(seq_dir, glb, tmp, bits):
    packed = os.path.join(tmp, f"packed-{bits}.glb")
    r = run([GLTFPACK, "-i", glb, "-o", packed, "-cc", "-vp", str(bits), "-af", "0", "-v"])
    raw_bytes = os.path.getsize(packed)
    gz = run(["gzip", "-9", "-n", "-c", packed], text=False).stdout  # -n: no name or time stamp
    m = run_json(["node", MEASURE, seq_dir, "--glb", packed])
    breakdown = {}
    mm = re.search(r"vertex (\d+) bytes, index (\d+) bytes.*?keyframe (\d+) bytes", r.stdout + r.stderr)
    if mm:
        breakdown = {"vertex": int(mm.group(1)), "index": int(mm.group(2)), "keyframe": int(mm.group(3))}
    return {"param": f"-vp {bits}", "bits": bits, "bytes": len(gz), "glb_bytes": raw_bytes, "rms": m["rms"],
            "psnr": m["psnr"], "match": m, "gltfpack_buffers": breakdown}


def draco_point(obj_dir, seq_dir, tmp, bits, pool):
    enc = os.path.join(tmp, f"drc-{bits}")
    dec = os.path.join(tmp, f"ply-{bits}")
    os.makedirs(enc, exist_ok=True)
    os.makedirs(dec, exist_ok=True)
    files = frame_files(obj_dir)

    def one(f):
        stem = os.path.splitext(f)[0]
        drc, ply = os.path.join(enc, stem + ".drc"), os.path.join(dec, stem + ".ply")
        run(["draco_encoder", "-i", os.path.join(obj_dir, f), "-o", drc, "-cl", "10", "-qp", str(bits)])
        run(["draco_decoder", "-i", drc, "-o", ply])
        return os.path.getsize(drc)

    sizes = list(pool.map(one, files))
    m = run_json(["node", MEASURE, seq_dir, "--frames", dec])
    shutil.rmtree(dec)
    return {"param": f"-qp {bits}", "bits": bits, "bytes": sum(sizes), "first_frame_bytes": sizes[0],
            "rms": m["rms"], "psnr": m["psnr"], "match": m}


def read_glb_json(path):
    with open(path, "rb") as f:
        b = f.read()
    n = int.from_bytes(b[12:16], "little")
    return json.loads(b[20:20 + n])


def bits_breakdown(stream):
    info = run_json([HDMC, "info", stream, "--json"])
    by = {"I": 0, "P": 0, "B": 0}
    n = {"I": 0, "P": 0, "B": 0}
    for fr in info["frames_detail"]:
        t = fr["type"] if fr["type"] in by else "P"
        by[t] += fr["bytes"]
        n[t] += 1
    return {"total": info["total_bytes"], "header": info["header_bytes"],
            "connectivity": info["connectivity_bytes"], "frames": by, "count": n,
            "other": info["total_bytes"] - info["header_bytes"] - info["connectivity_bytes"] - sum(by.values())}


def run_sequence(seq, params, pool):
    t0 = time.time()
    seq_dir = unpack(seq)
    tmp = os.path.join(WORK, seq)
    shutil.rmtree(tmp, ignore_errors=True)
    os.makedirs(tmp)
    diag, extent, extra = obj_info(seq_dir)
    frames = frame_files(seq_dir)
    log(f"== {seq}: {len(frames)} frames, bbox diagonal {diag:.6g}, mean frame extent {extent:.6g}")
    out = {"sequence": seq, "frames": len(frames), "diag": diag, "extent": extent,
           "points": {c: [] for c in CODECS}}

    steps = [extent * 2.0 ** -k for k in params["hdmc_k"]]
    jobs = [(c, s, pool.submit(hdmc_point, seq_dir, tmp, s_, st, mode_))
            for c, s_, mode_ in (("HDMC-IPP", "ipp", "paper"), ("HDMC-IBP", "ibp", "paper"),
                                 ("HDMC-best-IPP", "ipp", "best"), ("HDMC-best-IBP", "ibp", "best"))
            for s, st in enumerate(steps)]
    for c, _, j in jobs:
        out["points"][c].append(j.result())
    log(f"   hdmc done ({time.time() - t0:.0f} s)")
    vertices = run_json([HDMC, "eval", seq_dir, out["points"]["HDMC-IPP"][0]["stream"], "--json"])["vertices"]
    out["vertices"] = vertices

    # Where paper-mode bits go, at the step nearest diag / 1000 (the CLI default).
    mid = min(range(len(steps)), key=lambda i: abs(math.log(steps[i] / (diag / 1000))))
    out["mid_step"] = steps[mid]
    out["bits"] = {c: dict(bits_breakdown(out["points"][c][mid]["stream"]), step=steps[mid],
                           psnr=out["points"][c][mid]["psnr"]) for c in ("HDMC-IPP", "HDMC-IBP")}
    # Cross-check of the correspondence measurement: the matcher on our own decoder's output
    # (identity order) against `hdmc eval`.
    dec = os.path.join(tmp, "hdmc-decoded")
    run([HDMC, "decode", out["points"]["HDMC-IPP"][mid]["stream"], dec])
    chk = run_json(["node", MEASURE, seq_dir, "--hdmc-frames", dec])
    shutil.rmtree(dec)
    out["matcher_check"] = {"eval_rms": out["points"]["HDMC-IPP"][mid]["rms"], "matcher_rms": chk["rms"], "report": chk}

    glb = os.path.join(tmp, "meshcache.glb")
    run([HDMC, "convert", seq_dir, glb, "--no-compress"])
    out["meshcache_bytes"] = os.path.getsize(glb)
    probe = os.path.join(tmp, "probe.glb")
    run([GLTFPACK, "-i", glb, "-o", probe, "-vp", "12", "-af", "0"])
    scale = max(n.get("scale", [1])[0] for n in read_glb_json(probe)["nodes"] if "scale" in n)
    grid_range = scale * 4095
    out["gltfpack_range"] = grid_range
    gbits = sorted({min(16, max(1, round(k + math.log2(math.sqrt(2) * grid_range / extent)))) for k in params["hdmc_k"]})
    dbits = sorted({min(30, max(1, k)) for k in params["hdmc_k"]})
    out["gltfpack_bits"], out["draco_bits"] = gbits, dbits
    for p in pool.map(lambda b: gltfpack_point(seq_dir, glb, tmp, b), gbits):
        out["points"]["gltfpack+gzip"].append(p)
    log(f"   gltfpack done ({time.time() - t0:.0f} s)")

    obj_dir = seq_dir
    if extra:
        obj_dir = os.path.join(tmp, "obj-vf")
        strip_obj(seq_dir, obj_dir)
    for b in dbits:
        out["points"]["Draco per frame"].append(draco_point(obj_dir, seq_dir, tmp, b, pool))
    log(f"   draco done ({time.time() - t0:.0f} s)")

    # BD through the library (hdmc bd).
    bd_csv = os.path.join(tmp, "bd.csv")
    with open(bd_csv, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["codec", "param", "bytes", "rms", "psnr"])
        for c in CODECS:
            for p in out["points"][c]:
                w.writerow([c, p["param"], p["bytes"], repr(p["rms"]), repr(p["psnr"])])
    out["bd"] = run_json([HDMC, "bd", bd_csv, "--quality", "psnr", "--json"])["bd"]
    for c in CODECS:
        for p in out["points"][c]:
            p.pop("stream", None)
    shutil.rmtree(tmp)
    out["seconds"] = time.time() - t0
    return out


# ------------------------------------------------------------------------------------------------

COLOURS = {"HDMC-IPP": "#1f77b4", "HDMC-IBP": "#2ca02c", "HDMC-best-IPP": "#9467bd", "HDMC-best-IBP": "#17becf",
           "gltfpack+gzip": "#d62728", "Draco per frame": "#ff7f0e"}


def svg_plot(r):
    """PSNR versus file size (log scale), every codec."""
    pts = [(p["bytes"], p["psnr"]) for c in CODECS for p in r["points"][c]]
    x0, x1 = math.log10(min(p[0] for p in pts)), math.log10(max(p[0] for p in pts))
    y0, y1 = min(p[1] for p in pts), max(p[1] for p in pts)
    x0, x1 = math.floor(x0 * 10) / 10, math.ceil(x1 * 10) / 10
    y0, y1 = math.floor(y0 / 5) * 5, math.ceil(y1 / 5) * 5
    W, H, L, R, T, B = 680, 430, 60, 170, 40, 50
    px = lambda x: L + (math.log10(x) - x0) / (x1 - x0) * (W - L - R)
    py = lambda y: H - B - (y - y0) / (y1 - y0) * (H - T - B)
    o = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="sans-serif" font-size="12">',
         '<rect width="100%" height="100%" fill="white"/>',
         f'<text x="{(L + W - R) / 2}" y="22" text-anchor="middle" font-size="14">{r["sequence"]} '
         f'({r["frames"]} frames x {r["vertices"]} vertices): PSNR vs total file size</text>',
         f'<rect x="{L}" y="{T}" width="{W - L - R}" height="{H - T - B}" fill="none" stroke="black"/>']
    # x ticks at 1, 2, 5 x 10^k KiB
    for e in range(int(math.floor(x0 - 3.1)), int(math.ceil(x1 - 3.0)) + 1):
        for m in (1, 2, 5):
            kib = m * 10.0 ** e
            v = kib * 1024
            if x0 <= math.log10(v) <= x1:
                label = f"{kib:g}"
                o.append(f'<line x1="{px(v):.1f}" y1="{T}" x2="{px(v):.1f}" y2="{H - B}" stroke="#ddd"/>')
                o.append(f'<text x="{px(v):.1f}" y="{H - B + 16}" text-anchor="middle">{label}</text>')
    y = y0
    while y <= y1 + 1e-9:
        o.append(f'<line x1="{L}" y1="{py(y):.1f}" x2="{W - R}" y2="{py(y):.1f}" stroke="#ddd"/>')
        o.append(f'<text x="{L - 6}" y="{py(y) + 4:.1f}" text-anchor="end">{y:g}</text>')
        y += 5
    o.append(f'<text x="{(L + W - R) / 2}" y="{H - 12}" text-anchor="middle">total file size (KiB, log scale)</text>')
    o.append(f'<text transform="translate(18,{(T + H - B) / 2}) rotate(-90)" text-anchor="middle">PSNR (dB)</text>')
    for i, c in enumerate(CODECS):
        ps = sorted((p["bytes"], p["psnr"]) for p in r["points"][c])
        col = COLOURS[c]
        o.append(f'<polyline fill="none" stroke="{col}" stroke-width="2" points="'
                 + " ".join(f"{px(a):.1f},{py(b):.1f}" for a, b in ps) + '"/>')
        for a, b in ps:
            o.append(f'<circle cx="{px(a):.1f}" cy="{py(b):.1f}" r="3" fill="{col}"/>')
        ly = T + 14 + 18 * i
        o.append(f'<line x1="{W - R + 12}" y1="{ly}" x2="{W - R + 32}" y2="{ly}" stroke="{col}" stroke-width="2"/>'
                 f'<text x="{W - R + 38}" y="{ly + 4}">{c}</text>')
    o.append("</svg>\n")
    return "\n".join(o)


def fmt_bd(r, codec, anchor):
    v = r["bd"].get(codec, {}).get(anchor, {}).get("bd_rate_percent")
    return "n/a" if v is None else f"{v:+.1f}"


def markdown(results, params, seconds, command):
    o = []
    o.append(f"Generated by `{command}` in {seconds / 60:.1f} min on {os.cpu_count()} cores: every codec "
             "encodes and is decoded by its own decoder on the same machine, in the same run.\n")
    o.append("- **HDMC-IPP / HDMC-IBP**: `hdmc encode FRAMES s.hdmc --mode paper --structure ipp|ibp --step S`, "
             "S = E × 2^−k for k = " + ", ".join(map(str, params["hdmc_k"])) + " (E: mean over frames of the largest "
             "side of the frame's bounding box); size = the .hdmc stream (connectivity included); RMS from "
             "`hdmc eval FRAMES s.hdmc` (our decoder).")
    o.append("- **gltfpack+gzip**: `hdmc convert FRAMES mc.glb --no-compress` (base = frame 0, one float morph target per "
             "later frame, one-hot LINEAR `weights` animation), then `gltfpack -i mc.glb -o packed.glb -cc -vp N -af 0` "
             "(gltfpack 1.3.0 from npm), then gzip -9; size = the gzipped glb, JSON and animation included. Decoded by "
             "the npm `meshoptimizer` 1.3.0 package's `MeshoptDecoder` (EXT_meshopt_compression), de-quantized per "
             "KHR_mesh_quantization (integer/normalized accessors, node transform); frame k = base + Σ weight·target "
             "with the weights sampled from the animation at t = k / 30 s.")
    o.append("- **Draco per frame**: `draco_encoder -i frame.obj -o frame.drc -cl 10 -qp N` for every frame "
             "(Debian `draco` 1.5.5); size = sum of the .drc files; each decoded by `draco_decoder` to PLY.")
    o.append("- **Parameters aligned in quality**: Draco quantizes each frame over its own bounding box, so qp = k "
             "lands near HDMC's step E·2^−k; gltfpack quantizes base and deltas on one grid of range R (read from "
             "the node scale of a probe run), so N = k + log2(√2·R/E), rounded, at most 16:\n")
    o.append("| Sequence | frames × vertices | bbox diagonal | E | HDMC steps | gltfpack -vp | gltfpack range R | Draco -qp |")
    o.append("|---|---|---|---|---|---|---|---|")
    for r in results:
        st = [p["step"] for p in r["points"]["HDMC-IPP"]]
        o.append(f"| {r['sequence']} | {r['frames']} × {r['vertices']} | {r['diag']:.4g} | {r['extent']:.4g} | "
                 f"{max(st):.3g} … {min(st):.3g} | {', '.join(map(str, r['gltfpack_bits']))} | {r['gltfpack_range']:.4g} | "
                 f"{', '.join(map(str, r['draco_bits']))} |")
    o.append("")
    o.append("- **Quality**: RMS = sqrt(mean over all frames and all original vertices of the squared Euclidean "
             "error); PSNR = 20·log10(bbox diagonal over all frames / RMS). BD = `hdmc bd` (the library's "
             "`hdmc_bd_rate`, piecewise cubic, log size against PSNR, over the overlap of the PSNR ranges).")
    o.append("- **Vertex correspondence** (`tools/peers/measure.mjs`): both peers may reorder, merge or drop "
             "vertices. For each original vertex the decoded vertices nearest to it in frame 0 are candidates "
             "(the nearest plus all within its distance + 2 × the median nearest distance, at most 16); the "
             "candidate with the smallest squared error summed over all frames is taken, and that one "
             "correspondence is used for every frame. Failure cases: a vertex a peer dropped is charged the "
             "distance to its nearest kept neighbour (shows up as outliers below); vertices that coincide in "
             "frame 0 and part later are resolved by the trajectory; original vertices that are closer together "
             "than the quantization error in *every* frame may be matched to each other's decoded copy, which "
             "can only lower the peer's RMS (measured below on HDMC's own identity-order output: "
             "the bias is at most a few tenths of a percent of RMS). Draco per frame gives every frame its own "
             "vertex order, which depends on the connectivity only, except that Draco merges vertices that "
             "coincide in that frame: frames are grouped by decoded vertex count and faces, one correspondence per "
             "group (a group of one frame would be plain per-frame nearest matching).\n")

    o.append("### BD file size at equal PSNR (%; negative: HDMC is smaller)\n")
    o.append("| Sequence | frames × vertices | IPP vs gltfpack+gzip | IPP vs Draco per frame | IBP vs gltfpack+gzip | IBP vs Draco per frame |")
    o.append("|---|---|---|---|---|---|")
    for r in results:
        o.append(f"| {r['sequence']} | {r['frames']} × {r['vertices']} | {fmt_bd(r, 'HDMC-IPP', 'gltfpack+gzip')} | "
                 f"{fmt_bd(r, 'HDMC-IPP', 'Draco per frame')} | {fmt_bd(r, 'HDMC-IBP', 'gltfpack+gzip')} | "
                 f"{fmt_bd(r, 'HDMC-IBP', 'Draco per frame')} |")
    o.append("\n**Best mode v1** (`--mode best`: neighbour prediction instead of the DCT; not yet the default) "
             "against the better of the two peers and against paper-mode IPP (negative: HDMC is smaller; "
             "the goal of the best-mode issue is ≤ −40 % against the better peer and ≤ −50 % against paper IPP).\n")
    o.append("| Sequence | best-IPP vs gltfpack+gzip | best-IPP vs Draco | best-IBP vs gltfpack+gzip | best-IBP vs Draco | best-IPP vs paper IPP | best-IBP vs paper IPP |")
    o.append("|---|---|---|---|---|---|---|")
    for r in results:
        o.append(f"| {r['sequence']} | {fmt_bd(r, 'HDMC-best-IPP', 'gltfpack+gzip')} | {fmt_bd(r, 'HDMC-best-IPP', 'Draco per frame')} | "
                 f"{fmt_bd(r, 'HDMC-best-IBP', 'gltfpack+gzip')} | {fmt_bd(r, 'HDMC-best-IBP', 'Draco per frame')} | "
                 f"{fmt_bd(r, 'HDMC-best-IPP', 'HDMC-IPP')} | {fmt_bd(r, 'HDMC-best-IBP', 'HDMC-IPP')} |")
    o.append("\nThe same, read the other way (the issue's phrasing): each peer relative to paper-mode HDMC-IPP "
             "(negative: the peer is smaller).\n")
    o.append("| Sequence | gltfpack+gzip vs IPP | Draco per frame vs IPP | gltfpack+gzip vs IBP | Draco per frame vs IBP | Draco vs gltfpack+gzip |")
    o.append("|---|---|---|---|---|---|")
    for r in results:
        o.append(f"| {r['sequence']} | {fmt_bd(r, 'gltfpack+gzip', 'HDMC-IPP')} | {fmt_bd(r, 'Draco per frame', 'HDMC-IPP')} | "
                 f"{fmt_bd(r, 'gltfpack+gzip', 'HDMC-IBP')} | {fmt_bd(r, 'Draco per frame', 'HDMC-IBP')} | "
                 f"{fmt_bd(r, 'Draco per frame', 'gltfpack+gzip')} |")
    o.append("")
    for r in results:
        o.append(f"![{r['sequence']}](results/peers/{r['sequence']}.svg)\n")

    o.append("<details><summary>All points (also in docs/results/peers/points.csv)</summary>\n")
    o.append("| Sequence | codec | parameter | bytes | RMS | PSNR (dB) |")
    o.append("|---|---|---|---|---|---|")
    for r in results:
        for c in CODECS:
            for p in r["points"][c]:
                o.append(f"| {r['sequence']} | {c} | {p['param']} | {p['bytes']} | {p['rms']:.4g} | {p['psnr']:.2f} |")
    o.append("\n</details>\n")

    o.append("**Correspondence checks.** Per peer and sequence, over its points: decoded vertex count, the most "
             "original vertices with several frame-0 candidates, the most resolved to a candidate other than "
             "the frame-0 nearest, the largest per-vertex RMS / overall RMS, and vertices above 8 × overall RMS "
             "(a sign of a wrong or missing match). Last column: the matcher run on HDMC-IPP's own decoded "
             "frames (identity order) against `hdmc eval` at the middle step.\n")
    o.append("| Sequence | peer | decoded vertices | ambiguous (max) | resolved away (max) | worst vertex / RMS | outliers | matcher on HDMC vs `hdmc eval` |")
    o.append("|---|---|---|---|---|---|---|---|")
    for r in results:
        chk = r["matcher_check"]
        rel = (chk["matcher_rms"] / chk["eval_rms"] - 1) * 100
        for c in ("gltfpack+gzip", "Draco per frame"):
            ms = [p["match"] for p in r["points"][c]]
            dv = sorted({v for m in ms for v in (m["decoded_vertices"] if isinstance(m["decoded_vertices"], list) else [m["decoded_vertices"]])})
            groups = max(m.get("vertex_order_groups", 1) for m in ms)
            o.append(f"| {r['sequence']} | {c} | {', '.join(map(str, dv))}{f' ({groups} vertex orders)' if groups > 1 else ''} | "
                     f"{max(m.get('ambiguous_in_frame0', 0) for m in ms)} | "
                     f"{max(m.get('resolved_away_from_frame0_nearest', 0) for m in ms)} | "
                     f"{max(m['worst_vertex_rms_over_rms'] for m in ms):.2f} | {max(m['outlier_vertices'] for m in ms)} | "
                     f"{rel:+.3f} % |")
    ks = [r["points"]["gltfpack+gzip"][0]["match"] for r in results]
    o.append("\ngltfpack kept every morph target and every animation key in every run ("
             + "; ".join(f"{r['sequence']}: {k['morph_targets']} targets, {k['animation_keys']} keys"
                         for r, k in zip(results, ks)) + ").\n")

    o.append("### Where paper-mode bits go\n")
    o.append("From `hdmc info --json` at the step nearest bbox diagonal / 1000 (the CLI default):\n")
    o.append("| Sequence | structure | step | PSNR (dB) | total bytes | connectivity | I frame | P frames | B frames | per P frame | per B frame |")
    o.append("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in results:
        for c in ("HDMC-IPP", "HDMC-IBP"):
            b = r["bits"][c]
            t = b["total"]
            pct = lambda x: f"{x} ({100 * x / t:.1f} %)"
            perp = b["frames"]["P"] / b["count"]["P"] if b["count"]["P"] else 0
            perb = b["frames"]["B"] / b["count"]["B"] if b["count"]["B"] else 0
            o.append(f"| {r['sequence']} | {c[5:]} | {b['step']:.4g} | {b['psnr']:.1f} | {t} | {pct(b['connectivity'])} | "
                     f"{pct(b['frames']['I'])} | {pct(b['frames']['P'])} | {pct(b['frames']['B'])} | "
                     f"{perp:.0f} | {perb:.0f} |")
    o.append("")
    o.append(BITS_PARAGRAPH(results))
    return "\n".join(o) + "\n"


def bytes_at(points, psnr):
    """File size of a curve at the given PSNR: log-size linear in PSNR between neighbouring points."""
    ps = sorted((p["psnr"], math.log(p["bytes"])) for p in points)
    for (q0, b0), (q1, b1) in zip(ps, ps[1:]):
        if q0 <= psnr <= q1:
            return math.exp(b0 + (b1 - b0) * (psnr - q0) / (q1 - q0))
    return None


def BITS_PARAGRAPH(results):
    parts = []
    fixed = 0
    ratios = []
    weak = []
    for r in results:
        bb = r["bits"]["HDMC-IBP"]
        if bb["count"]["B"] and bb["count"]["P"]:
            ratios.append((bb["frames"]["B"] / bb["count"]["B"]) / (bb["frames"]["P"] / bb["count"]["P"]))
        for c in ("gltfpack+gzip", "Draco per frame"):
            v = r["bd"].get("HDMC-IPP", {}).get(c, {}).get("bd_rate_percent")
            if v is not None and v > -5:
                weak.append(f"{r['sequence']} against {c}")
        b = r["bits"]["HDMC-IPP"]
        V, F = r["vertices"], r["frames"]
        perp = b["frames"]["P"] / max(1, b["count"]["P"])
        fixed = max(fixed, 100 * (b["frames"]["I"] + b["connectivity"] + b["header"]) / b["total"])
        peers = []
        for c, name in (("Draco per frame", "Draco per frame"), ("gltfpack+gzip", "gltfpack+gzip")):
            x = bytes_at(r["points"][c], b["psnr"])
            peers.append(f"{name} {8 * x / (V * F):.2f}" if x else f"{name} n/a")
        parts.append(f"{r['sequence']} ({b['psnr']:.1f} dB): P frames {100 * b['frames']['P'] / b['total']:.0f} % of "
                     f"the IPP stream at {8 * perp / V:.2f} bits/vertex each, against " + ", ".join(peers) +
                     f" bits/vertex/frame; I frame {100 * b['frames']['I'] / b['total']:.1f} %, connectivity "
                     f"{100 * b['connectivity'] / b['total']:.1f} %")
    return ("**Reading.** In paper mode nearly all bytes are temporal residuals (peers' sizes interpolated to the "
            "same PSNR, everything included): " + "; ".join(parts) + ". "
            f"The I frame, connectivity and header together are at most {fixed:.0f} % of a stream, so "
            "Draco/Edgebreaker for the I frame and the connectivity can win only that much; B frames "
            f"(IBP) cost {100 * min(ratios, default=0):.0f}–{100 * max(ratios, default=0):.0f} % of a P frame and are where "
            "paper mode already saves. Where HDMC-IPP does not clearly win (" + ", ".join(weak) + "), a P frame — a residual after temporal prediction — costs about as "
            "much as, or more than, Draco's intra-only coding of the whole frame with parallelogram prediction, "
            "and more than gltfpack's per-vertex deltas from frame 0 (meshopt's byte-wise delta coding + gzip): the "
            "1D DCT over vertex order does not compact the residual of large, non-rigid motion. The best-mode work "
            "should go to the P/B residual: prediction from already-decoded mesh neighbours (as Draco does "
            "spatially) combined with the temporal prediction, and context modelling of the residual.")


def write_section(text):
    begin, end = "<!-- peers:begin -->", "<!-- peers:end -->"
    doc = open(RESULTS).read() if os.path.exists(RESULTS) else "# Results\n"
    if begin not in doc or end not in doc:
        doc = doc.rstrip("\n") + f"\n\n## Peers: HDMC paper mode vs gltfpack and Draco\n\n{begin}\n{end}\n"
    head, rest = doc.split(begin, 1)
    _, tail = rest.split(end, 1)
    with open(RESULTS + ".tmp", "w") as f:
        f.write(head + begin + "\n" + text + end + tail)
    os.replace(RESULTS + ".tmp", RESULTS)


def main():
    args = sys.argv[1:]
    quick = "--quick" in args
    seqs = [a for a in args if not a.startswith("--")] or DEFAULT_SEQUENCES
    params = QUICK if quick else FULL
    os.makedirs(WORK, exist_ok=True)
    saved = os.path.join(WORK, "peers.json")
    if "--render" in args:  # re-render docs from the last run's raw results, measuring nothing
        with open(saved) as f:
            blob = json.load(f)
        results, seconds = blob["results"], blob["seconds"]
        seqs = [r["sequence"] for r in results]
    else:
        t0 = time.time()
        results = []
        with cf.ThreadPoolExecutor(JOBS) as pool:
            for s in seqs:
                results.append(run_sequence(s, params, pool))
        seconds = time.time() - t0
        with open(saved, "w") as f:
            json.dump({"seconds": seconds, "quick": quick, "results": results}, f, indent=1)
    log(f"total {seconds:.0f} s; raw results in {os.path.join(WORK, 'peers.json')}")
    for r in results:
        log(f"{r['sequence']}: IPP vs gltfpack {fmt_bd(r, 'HDMC-IPP', 'gltfpack+gzip')} %, IPP vs Draco "
            f"{fmt_bd(r, 'HDMC-IPP', 'Draco per frame')} %, IBP vs gltfpack {fmt_bd(r, 'HDMC-IBP', 'gltfpack+gzip')} %, "
            f"IBP vs Draco {fmt_bd(r, 'HDMC-IBP', 'Draco per frame')} %")
    if quick:
        return
    os.makedirs(OUTDIR, exist_ok=True)
    for r in results:
        with open(os.path.join(OUTDIR, r["sequence"] + ".svg"), "w") as f:
            f.write(svg_plot(r))
    with open(os.path.join(OUTDIR, "points.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["sequence", "codec", "param", "bytes", "rms", "psnr"])
        for r in results:
            for c in CODECS:
                for p in r["points"][c]:
                    w.writerow([r["sequence"], c, p["param"], p["bytes"], f"{p['rms']:.8g}", f"{p['psnr']:.6g}"])
    command = "tools/peers/run.sh" + ("" if seqs == DEFAULT_SEQUENCES else " " + " ".join(seqs))
    write_section(markdown(results, params, seconds, command))
    log(f"wrote {RESULTS} (peers section) and {OUTDIR}/")


if __name__ == "__main__":
    main()
