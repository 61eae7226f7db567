#!/usr/bin/env python3
"""hdmc against gltfpack -cz on real glTF assets with morph targets (python3 standard library only).

For each asset IN.glb:
  hdmc:     `hdmc encode IN.glb OUT.glb` (default options), read back through `hdmc decode OUT.glb
            plain.glb` (plain accessors; works whether OUT.glb uses EXT_meshopt_compression and
            KHR_mesh_quantization or not);
  gltfpack: `gltfpack -i IN.glb -o P.glb -cz` (its defaults) and `-cz -vp N` for N = 8..16
            (npm gltfpack; KHR_meshopt_compression, decoded by npm meshoptimizer's MeshoptDecoder).
Every file is measured as written, gzip -9 -n and brotli -q 11. Quality (gltf_compare.mjs, in world
space, rest pose): morph RMS = RMS over every POSITION target delta of every input vertex of every
primitive with targets; static error = max and RMS over every input vertex of every primitive of the
base POSITION. Both hdmc (which reorders the vertices of meshes without targets) and gltfpack
(which reorders and welds vertices) are matched the same way: an input vertex is matched to the nearest
coded vertex in world space, ties among close ones broken by the target deltas (details and
failure cases in gltf_compare.mjs; any bias of that matching is in gltfpack's favour).

The gltfpack choice: the smallest (as written) of the -cz -vp N files whose morph RMS is at most
hdmc's and whose static error (max and RMS) is at most that of gltfpack's default -cz file; "none"
if no N qualifies. Ratio = hdmc bytes / chosen gltfpack bytes (below 1: hdmc is smaller).
Only measured figures are printed.

usage: assets.py [--json] [--keep] [ASSET ...]
  ASSET: a .glb path, or a name in the data folder (Horse, RobotExpressive, flamingo); default:
         every .glb there.
  --json: print all measurements as one JSON object instead of the table.
  --keep: keep the coded files under WORK/assets (default: removed).
environment: HDMC (default build/hdmc), HDMC_SHARED_DIR (default ../shared; data in
             HDMC_SHARED_DIR/data/gltf), WORK (default build/peers), JOBS (default 2).
Run tools/peers/run.sh first once (or npm ci in tools/peers) for gltfpack and meshoptimizer.
"""
import concurrent.futures as cf
import json
import os
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
HDMC = os.path.abspath(os.path.join(ROOT, os.environ.get("HDMC", "build/hdmc")))
SHARED = os.path.abspath(os.path.join(ROOT, os.environ.get("HDMC_SHARED_DIR", "../shared")))
DATA = os.path.join(SHARED, "data", "gltf")
WORK = os.path.join(os.path.abspath(os.path.join(ROOT, os.environ.get("WORK", "build/peers"))), "assets")
GLTFPACK = os.path.join(HERE, "node_modules", ".bin", "gltfpack")
COMPARE = os.path.join(HERE, "gltf_compare.mjs")
JOBS = int(os.environ.get("JOBS", "2"))
BITS = list(range(8, 17))


class Failure(Exception):
    pass


def run(cmd, binary=False):
    try:
        r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    except OSError as e:
        raise Failure(f"{cmd[0]}: {e.strerror}")
    if r.returncode != 0:
        err = r.stderr.decode(errors="replace").strip().splitlines() or [f"exit status {r.returncode}"]
        raise Failure(f"{os.path.basename(cmd[0])} {' '.join(os.path.basename(str(c)) for c in cmd[1:3])}: {err[-1]}")
    return r.stdout if binary else r.stdout.decode()


def sizes(path):
    """Bytes as written, gzip -9 -n (no name or time stamp) and brotli -q 11."""
    return {"written": os.path.getsize(path),
            "gzip": len(run(["gzip", "-9", "-n", "-c", path], binary=True)),
            "brotli": len(run(["brotli", "-q", "11", "-c", path], binary=True))}


def compare(inp, coded):
    return json.loads(run(["node", COMPARE, inp, coded]))


def quality(m, identity):
    """The figures used: vertex i against vertex i when the file keeps the order and identity is
    asked for (hdmc), else the matched ones (gltfpack)."""
    src = m["identity_order"] if identity and m.get("identity_order") else m
    return {"morph_rms": src["morph_rms"], "static_rms": src["static_rms"], "static_max": src["static_max"],
            "order": "identity" if src is not m else "matched"}


def measure_hdmc(inp, tmp):
    out, plain = os.path.join(tmp, "hdmc.glb"), os.path.join(tmp, "hdmc-plain.glb")
    run([HDMC, "encode", inp, out])
    run([HDMC, "decode", out, plain])
    m = compare(inp, plain)
    # Matched like gltfpack's: hdmc reorders the vertices of meshes without targets (cache and fetch
    # order), so vertex i against vertex i would compare unrelated vertices there.
    return {"command": "hdmc encode IN OUT.glb", "bytes": sizes(out), **quality(m, False), "compare": m,
            "extensions": m.get("coded_extensions", [])}


def measure_gltfpack(inp, tmp, bits):
    name = "gltfpack-cz" + (f"-vp{bits}" if bits else "")
    out = os.path.join(tmp, name + ".glb")
    args = ["-cz"] + (["-vp", str(bits)] if bits else [])
    run([GLTFPACK, "-i", inp, "-o", out] + args)
    m = compare(inp, out)
    return {"command": "gltfpack " + " ".join(args), "bits": bits, "bytes": sizes(out), **quality(m, False),
            "compare": m, "extensions": m.get("coded_extensions", [])}


def morph_ok(hdmc, c):
    return c["morph_rms"] is not None and hdmc["morph_rms"] is not None and c["morph_rms"] <= hdmc["morph_rms"]


def static_ok(default, c):
    return c["static_max"] <= default["static_max"] and c["static_rms"] <= default["static_rms"]


def choose(hdmc, default, candidates):
    ok = [c for c in candidates if morph_ok(hdmc, c) and static_ok(default, c)]
    return min(ok, key=lambda c: (c["bytes"]["written"], c["bits"])) if ok else None


def measure_asset(inp, pool, keep):
    name = os.path.splitext(os.path.basename(inp))[0]
    tmp = os.path.join(WORK, name)
    shutil.rmtree(tmp, ignore_errors=True)
    os.makedirs(tmp)
    try:
        jobs = [pool.submit(measure_hdmc, inp, tmp), pool.submit(measure_gltfpack, inp, tmp, None)]
        jobs += [pool.submit(measure_gltfpack, inp, tmp, n) for n in BITS]
        hdmc, default, *vp = [j.result() for j in jobs]
    finally:
        if not keep:
            shutil.rmtree(tmp, ignore_errors=True)
    if hdmc["morph_rms"] is None:
        raise Failure(f"{inp}: no morph targets in the input")
    choice = choose(hdmc, default, vp)
    r = {"asset": name, "input": inp, "input_bytes": os.path.getsize(inp), "hdmc": hdmc,
         "gltfpack_default": default, "gltfpack_vp": vp, "choice_bits": choice["bits"] if choice else None}
    if choice:
        r["ratio"] = {t: hdmc["bytes"][t] / choice["bytes"][t] for t in ("written", "brotli", "gzip")}
    return r


def g4(x):
    return "n/a" if x is None else f"{x:.4g}"


def table(results):
    o = ["| asset | hdmc as written | hdmc brotli | hdmc gzip | hdmc morph RMS | gltfpack choice | its morph RMS | "
         "gltfpack as written | gltfpack brotli | gltfpack gzip | hdmc/gltfpack as written | hdmc/gltfpack brotli |",
         "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in results:
        h = r["hdmc"]
        c = next((x for x in r["gltfpack_vp"] if x["bits"] == r["choice_bits"]), None)
        hb = h["bytes"]
        row = [r["asset"], hb["written"], hb["brotli"], hb["gzip"],
               g4(h["morph_rms"]) + (" (matched)" if h["order"] != "identity" else "")]
        if c:
            cb = c["bytes"]
            row += [f"-cz -vp {c['bits']}", g4(c["morph_rms"]), cb["written"], cb["brotli"], cb["gzip"],
                    f"{r['ratio']['written']:.3f}", f"{r['ratio']['brotli']:.3f}"]
        else:
            row += ["none of -vp 8..16 qualifies"] + ["n/a"] * 6
        o.append("| " + " | ".join(map(str, row)) + " |")
    o += ["", "Errors in world space (rest pose; the input's units). hdmc and gltfpack both "
          "matched by nearest position (gltf_compare.mjs). A choice needs morph RMS <= hdmc's and static max and "
          "RMS <= gltfpack default's; *meets*: which of the two a file meets.", "",
          "| asset | file | bytes as written | brotli | gzip | morph RMS | static max | static RMS | meets |",
          "|---|---|---|---|---|---|---|---|---|"]
    for r in results:
        rows = [("hdmc encode", r["hdmc"]), ("gltfpack -cz (default)", r["gltfpack_default"])]
        rows += [(f"gltfpack -cz -vp {x['bits']}" + (" (choice)" if x["bits"] == r["choice_bits"] else ""), x)
                 for x in r["gltfpack_vp"]]
        for label, x in rows:
            b = x["bytes"]
            meets = "—" if x is r["hdmc"] else ", ".join(k for k, ok in (
                ("morph", morph_ok(r["hdmc"], x)), ("static", static_ok(r["gltfpack_default"], x))) if ok) or "neither"
            o.append(f"| {r['asset']} | {label} | {b['written']} | {b['brotli']} | {b['gzip']} | {g4(x['morph_rms'])} | "
                     f"{g4(x['static_max'])} | {g4(x['static_rms'])} | {meets} |")
    return "\n".join(o)


def assets_from(args):
    if not args:
        if not os.path.isdir(DATA):
            raise Failure(f"no data folder {DATA} (set HDMC_SHARED_DIR, or name .glb files)")
        names = sorted(f for f in os.listdir(DATA) if f.lower().endswith(".glb"))
        if not names:
            raise Failure(f"no .glb files in {DATA}")
        return [os.path.join(DATA, f) for f in names]
    out = []
    for a in args:
        p = a if os.path.exists(a) else os.path.join(DATA, a if a.lower().endswith(".glb") else a + ".glb")
        if not os.path.isfile(p):
            raise Failure(f"{a}: no such file (nor {p})")
        with open(p, "rb") as f:
            if f.read(4) != b"glTF":
                raise Failure(f"{a}: not a .glb file")
        out.append(os.path.abspath(p))
    return out


def main(argv):
    if "-h" in argv or "--help" in argv:
        print(__doc__.strip())
        return 0
    opts = [a for a in argv if a.startswith("-")]
    bad = [a for a in opts if a not in ("--json", "--keep")]
    if bad:
        raise Failure(f"unknown option {bad[0]} (see --help)")
    inputs = assets_from([a for a in argv if not a.startswith("-")])
    for tool, hint in ((HDMC, "build hdmc first (cmake --build build) or set HDMC"),
                       (GLTFPACK, "run npm ci in tools/peers (or tools/peers/run.sh)")):
        if not os.access(tool, os.X_OK):
            raise Failure(f"{tool} not found: {hint}")
    for tool in ("node", "gzip", "brotli"):
        if not shutil.which(tool):
            raise Failure(f"{tool} not found (apt-get install {'nodejs' if tool == 'node' else tool})")
    os.makedirs(WORK, exist_ok=True)
    with cf.ThreadPoolExecutor(JOBS) as pool:
        results = [measure_asset(p, pool, "--keep" in opts) for p in inputs]
    if "--json" in opts:
        print(json.dumps({"hdmc": HDMC, "gltfpack": run([GLTFPACK, "-v"]).strip().splitlines()[0],
                          "bits": BITS, "results": results}, indent=1))
    else:
        print(table(results))
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv[1:]))
    except Failure as e:
        print(f"assets.py: {e}", file=sys.stderr)
        sys.exit(1)
    except KeyboardInterrupt:
        sys.exit(130)
