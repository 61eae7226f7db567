#!/usr/bin/env python3
"""Turns /tmp/bme/out/all.json (from run.py) plus docs/results/peers/points.csv into the markdown
tables of the docs/RESULTS.md section "best-mode-exploration". Prints to stdout.
Usage: python3 tools/experiments/report.py /tmp/bme"""
import csv, json, math, os, subprocess, sys

ROOT = sys.argv[1] if len(sys.argv) > 1 else "/tmp/bme"
HDMC = "build/hdmc"
A = "identity/dct/zero"
SEQS = ["chickenCrossing", "pcow", "horse-gallop"]
R = json.load(open(os.path.join(ROOT, "out", "all.json")))
peers = {}
for row in csv.DictReader(open("docs/results/peers/points.csv")):
    if row["codec"] in ("gltfpack+gzip", "Draco per frame"):
        peers.setdefault(row["sequence"], []).append((row["codec"], int(row["bytes"]), float(row["rms"])))


def bd_all(seq, anchors):
    path = os.path.join(ROOT, "out", "_bd_%s.csv" % seq)
    with open(path, "w") as f:
        f.write("codec,bytes,rms\n")
        for c, v in R[seq]["curves"].items():
            if c.endswith(":first_frames"):
                continue
            for b, r in v:
                f.write("%s,%d,%r\n" % (c, b, r))
        for c, b, r in peers[seq]:
            f.write("%s,%d,%r\n" % (c, b, r))
    j = json.loads(subprocess.run([HDMC, "bd", path, "--quality", "rms", "--anchors", ",".join(anchors), "--json"],
                                  check=True, capture_output=True, text=True).stdout)
    return j["bd"]


def at_rms(curve, rms):
    c = sorted(curve, key=lambda p: p[1])
    for (b0, r0), (b1, r1) in zip(c, c[1:]):
        if r0 <= rms <= r1:
            t = (math.log(rms) - math.log(r0)) / (math.log(r1) - math.log(r0))
            return math.exp(math.log(b0) + t * (math.log(b1) - math.log(b0)))
    return float("nan")


BD = {s: bd_all(s, [A, "gltfpack+gzip", "Draco per frame"]) for s in SEQS}


def bdv(seq, c, anchor=A):
    v = BD[seq].get(c, {}).get(anchor, {}).get("bd_rate_percent")
    return "n/a" if v is None else "%+.1f" % v


def mid(seq, c):
    cur = R[seq]["curves"]
    b0, r0 = cur[A][2]  # step = diag/1000
    b = at_rms(cur[c], r0)
    return "%+.1f" % (100 * (b / b0 - 1)) if b == b else "n/a"


ROWS = [
    ("1. order: BFS from vertex 0 (exact, `hdmc rd` on renumbered OBJ)", "hdmc-rd/bfs"),
    ("1. order: reverse Cuthill–McKee (exact, `hdmc rd`)", "hdmc-rd/rcm"),
    ("1. order: Morton (frame 0, 10 bits/axis) (exact, `hdmc rd`)", "hdmc-rd/morton"),
    ("2. neighbour prediction of the residual, no DCT (exact)", "identity/nbr/zero"),
    ("3a. paper's single {0,1,EOF} model (estimator check)", A + "+est_a"),
    ("3b. contexts per unary position (est.)", A + "+est_b"),
    ("3c. 3b × frequency band (est.)", A + "+est_band"),
    ("3c. 3b × \\|q\\| of the same coefficient in the reference (est.)", A + "+est_ref"),
    ("3d. 3b × \\|q[i−1]\\|+\\|q[i−2]\\| (est.)", A + "+est_prev"),
    ("3d. 3b × ref × prev (est.)", A + "+est_refprev"),
    ("4. first-order predictor in every P frame (exact)", "identity/dct/first"),
    ("4. per-frame best of zero/first order (exact)", "identity/dct/best"),
    ("combo: RCM + band contexts (est.)", "rcm/dct/zero+est_band"),
    ("combo: per-frame best + band contexts (est.)", "identity/dct/best+est_band"),
    ("combo: neighbour prediction + per-frame best (exact)", "identity/nbr/best"),
    ("combo: neighbour prediction + per-frame best + ref×prev contexts (est.)", "identity/nbr/best+est_refprev"),
]

print("| technique | " + " | ".join("%s BD %%" % s for s in SEQS) + " | " + " | ".join("%s @RMS(Δ₀) %%" % s for s in SEQS) + " |")
print("|---|" + "---:|" * (2 * len(SEQS)))
for label, c in ROWS:
    print("| %s | %s | %s |" % (label, " | ".join(bdv(s, c) for s in SEQS), " | ".join(mid(s, c) for s in SEQS)))
print()
print("Against the peers (BD file size at equal RMS over the overlap of RMS ranges, peers' points from docs/results/peers/points.csv; negative: ours smaller):")
print()
print("| curve | " + " | ".join("%s vs gltfpack+gzip | %s vs Draco" % (s, s) for s in SEQS) + " |")
print("|---|" + "---:|" * (2 * len(SEQS)))
for label, c in [("paper IPP (this run's steps)", A), ("neighbour pred. + per-frame best (exact)", "identity/nbr/best"),
                 ("neighbour pred. + per-frame best + ref×prev contexts (est.)", "identity/nbr/best+est_refprev"),
                 ("per-frame best + band contexts (est.)", "identity/dct/best+est_band")]:
    print("| %s | %s |" % (label, " | ".join("%s | %s" % (bdv(s, c, "gltfpack+gzip"), bdv(s, c, "Draco per frame")) for s in SEQS)))
print()
print("Points (bytes, RMS) per step Δ₀·{4, 2, 1, ½}, Δ₀ = diag/1000:")
print()
for s in SEQS:
    cur = R[s]["curves"]
    print("- %s (Δ₀ = %.5g): " % (s, R[s]["steps"][2]) + "; ".join(
        "%s: %s%s" % (c, ", ".join("%d/%.4g" % (b, r) for b, r in cur[c]),
                      (" (first-order frames %s)" % cur[c + ":first_frames"]) if c + ":first_frames" in cur and "best" in c else "")
        for c in [A, "identity/dct/best", "hdmc-rd/rcm", "identity/nbr/zero", "identity/nbr/best"]))
