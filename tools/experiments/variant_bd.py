#!/usr/bin/env python3
"""BD file size of one `hdmc encode` variant against the curves of the last peers run.

Encodes SEQUENCE (OBJ frames under WORK/seq, as tools/peers/run.sh leaves them) at the peers
harness's steps E * 2^-k, k = 6..12, measures each stream with `hdmc eval` against the original
frames, and prints the variant's BD file size at equal PSNR against gltfpack+gzip, Draco per
frame and the HDMC rows of docs/results/peers/points.csv (`hdmc bd`, PCHIP). For quick scans
of encoder parameters between full runs of the harness.

usage: tools/experiments/variant_bd.py HDMC SEQUENCE LABEL [hdmc encode args ...]
       (environment: WORK, default build/peers)"""
import csv, json, math, os, subprocess, sys, tempfile
from concurrent.futures import ThreadPoolExecutor

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "tools", "peers"))
import peers  # noqa: E402  (obj_info: the harness's own E and diagonal)

if len(sys.argv) < 4:
    sys.exit(__doc__)
hdmc, seq, label, extra = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4:]
frames = os.path.join(os.path.abspath(os.environ.get("WORK", os.path.join(ROOT, "build", "peers"))), "seq", seq)
if not os.path.isdir(frames):
    sys.exit(f"variant_bd.py: {frames} is missing: run tools/peers/run.sh first")
diagonal, extent, _, _ = peers.obj_info(frames)
tmp = tempfile.mkdtemp(prefix="variant_bd.")


def point(k):
    out = os.path.join(tmp, f"{k}.hdmc")
    subprocess.run([hdmc, "encode", frames, out, "--step", repr(extent * 2.0 ** -k)] + extra,
                   check=True, capture_output=True)
    e = json.loads(subprocess.run([hdmc, "eval", frames, out, "--json"], check=True, capture_output=True).stdout)
    return os.path.getsize(out), 20 * math.log10(diagonal / e["rms"])


with ThreadPoolExecutor(os.cpu_count() or 1) as pool:
    points = list(pool.map(point, range(6, 13)))
anchors = ["gltfpack+gzip", "Draco per frame", "HDMC paper IPP", "HDMC best IPP", "HDMC best IBP"]
table = os.path.join(tmp, "points.csv")
with open(table, "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["codec", "bytes", "psnr"])
    for r in csv.DictReader(open(os.path.join(ROOT, "docs", "results", "peers", "points.csv"))):
        if r["sequence"] == seq and r["codec"] in anchors:
            w.writerow([r["codec"], r["bytes"], r["psnr"]])
    for b, p in points:
        w.writerow([label, b, p])
res = json.loads(subprocess.run([hdmc, "bd", table, "--anchors", ",".join(anchors), "--json"],
                                check=True, capture_output=True).stdout)
cells = {a: v["bd_rate_percent"] for a, v in res["bd"][label].items()}
print(seq, label, " ".join(f"{a}: {v:+.1f}" if v is not None else f"{a}: n/a" for a, v in cells.items()))
