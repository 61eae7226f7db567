#!/usr/bin/env python3
"""Best-mode exploration: drives tools/experiments/probe.cpp and `build/hdmc rd` on the shared
sequences and prints the tables of the docs/RESULTS.md section "best-mode-exploration".

Usage (from the repository root, after `cmake --build build --target hdmc`):
  g++ -O2 -std=c++17 -ffp-contract=off -Ilib tools/experiments/probe.cpp build/libhdmc.a -o /tmp/bme/bin/probe
  python3 tools/experiments/run.py /tmp/bme        # expects /tmp/bme/data/<seq>/*.obj (unpacked tars)

Writes /tmp/bme/out/<seq>.csv (all points) and /tmp/bme/out/report.md. Single-threaded.
"""
import csv, io, json, math, os, subprocess, sys

ROOT = sys.argv[1] if len(sys.argv) > 1 else "/tmp/bme"
HDMC = "build/hdmc"
PROBE = os.path.join(ROOT, "bin/probe")
SEQS = {"chickenCrossing": 19.07, "pcow": 6.302, "horse-gallop": 2.708}  # bbox diagonal (docs/RESULTS.md peers table)
MULT = [4, 2, 1, 0.5]
EST = ["est_a", "est_b", "est_band", "est_ref", "est_prev", "est_refprev"]
VARIANTS = [
    ("identity", "dct", "zero"), ("identity", "dct", "first"), ("identity", "dct", "best"),
    ("bfs", "dct", "zero"), ("rcm", "dct", "zero"), ("morton", "dct", "zero"),
    ("identity", "nbr", "zero"), ("identity", "nbr", "best"),
]


def probe(seq, steps, order, spatial, temporal):
    out = subprocess.run([PROBE, os.path.join(ROOT, "data", seq), "--order", order, "--spatial", spatial,
                          "--temporal", temporal, "--steps", ",".join("%.6g" % s for s in steps)],
                         check=True, capture_output=True, text=True).stdout
    return list(csv.DictReader(io.StringIO(out)))


def hdmc_rd(d, steps):
    j = json.loads(subprocess.run([HDMC, "rd", d, "--steps", ",".join("%.6g" % s for s in steps), "--structures", "ipp",
                                   "--threads", "1", "--json"], check=True, capture_output=True, text=True).stdout)
    return [(p["bytes"], p["rms"]) for p in j["points"]]


def bd(points, anchor):
    """points: list of (codec, bytes, rms). BD file size % at equal RMS vs anchor, via `hdmc bd`."""
    path = os.path.join(ROOT, "out", "_bd.csv")
    with open(path, "w") as f:
        f.write("codec,bytes,rms\n")
        for c, b, r in points:
            f.write("%s,%s,%s\n" % (c, b, r))
    j = json.loads(subprocess.run([HDMC, "bd", path, "--quality", "rms", "--anchors", anchor, "--json"],
                                  check=True, capture_output=True, text=True).stdout)
    return j


def at_rms(curve, rms):
    """log-log interpolation of bytes at a given RMS on a curve [(bytes, rms)]."""
    c = sorted(curve, key=lambda p: p[1])
    for (b0, r0), (b1, r1) in zip(c, c[1:]):
        if r0 <= rms <= r1:
            t = (math.log(rms) - math.log(r0)) / (math.log(r1) - math.log(r0))
            return math.exp(math.log(b0) + t * (math.log(b1) - math.log(b0)))
    return float("nan")


def main():
    os.makedirs(os.path.join(ROOT, "out"), exist_ok=True)
    report = {}
    for seq, diag in SEQS.items():
        steps = [diag / 1000 * m for m in MULT]
        curves = {}
        for order, spatial, temporal in VARIANTS:
            rows = probe(seq, steps, order, spatial, temporal)
            name = "%s/%s/%s" % (order, spatial, temporal)
            curves[name] = [(int(r["bytes"]), float(r["rms"])) for r in rows]
            for e in EST:
                curves[name + "+" + e] = [(int(r[e]), float(r["rms"])) for r in rows]
            curves[name + ":first_frames"] = [int(r["first_frames"]) for r in rows]
            print(seq, name, [(r["bytes"], r["rms"], r["first_frames"]) for r in rows], flush=True)
        # cross-check: reordered OBJ sequences through the real encoder
        for order in ["identity", "bfs", "rcm", "morton"]:
            d = os.path.join(ROOT, "data", seq) if order == "identity" else os.path.join(ROOT, "reordered", seq + "-" + order)
            if order != "identity" and not os.path.isdir(d):
                os.makedirs(d)
                subprocess.run([PROBE, os.path.join(ROOT, "data", seq), "--order", order, "--write", d], check=True)
            curves["hdmc-rd/" + order] = hdmc_rd(d, steps)
            print(seq, "hdmc rd", order, curves["hdmc-rd/" + order], flush=True)
        anchor = "identity/dct/zero"
        pts = [(c, b, r) for c, v in curves.items() if not c.endswith(":first_frames") for b, r in v]
        j = bd(pts, anchor)
        report[seq] = {"steps": steps, "curves": curves, "bd": j}
        with open(os.path.join(ROOT, "out", seq + ".json"), "w") as f:
            json.dump(report[seq], f, indent=1)
    with open(os.path.join(ROOT, "out", "all.json"), "w") as f:
        json.dump(report, f, indent=1)


if __name__ == "__main__":
    main()
