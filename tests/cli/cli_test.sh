#!/usr/bin/env bash
# The hdmc command line as a user meets it: the main job on the built-in sample, the JSON
# contracts, error handling (one line, non-zero exit, no output left behind), rd and bd.
# usage: tests/cli/cli_test.sh path/to/hdmc
set -uo pipefail
hdmc=${1:?usage: cli_test.sh path/to/hdmc}
work=$(mktemp -d /tmp/hdmc-cli.XXXXXX)
trap 'rm -rf "$work"' EXIT
passed=0 failed=0
ok() { echo "ok   $1"; passed=$((passed + 1)); }
bad() { echo "FAIL $1"; failed=$((failed + 1)); }
check() { local d=$1; shift; if "$@" >"$work/log" 2>&1; then ok "$d"; else bad "$d"; cat "$work/log"; fi; }
json() { python3 -c "import json,sys; j=json.load(open('$1')); sys.exit(0 if ($2) else 1)"; }

"$hdmc" sample "$work/frames" --frames 20 --rings 10 --segments 12 >/dev/null
check "sample writes 20 frames" test -f "$work/frames/20.obj"
check "encode" "$hdmc" encode "$work/frames" "$work/s.hdmc" --step 0.004 --structure ibp --json
"$hdmc" encode "$work/frames" "$work/s.hdmc" --step 0.004 --structure ibp --json >"$work/enc.json"
check "encode --json reports size, ratio and RMS" json "$work/enc.json" "j['bytes'] > 0 and j['ratio'] > 1 and 0 < j['rms'] < 0.004"
"$hdmc" info "$work/s.hdmc" --json >"$work/info.json"
check "info --json has the contract's fields" json "$work/info.json" \
  "all(k in j for k in ['vertices','frames','triangles','step','structure','total_bytes','header_bytes','connectivity_bytes','frames_detail']) and len(j['frames_detail']) == 20 and j['structure'] == 'ibp' and all(set(f) >= {'index','type','refs','bytes'} for f in j['frames_detail'])"
check "info: frame bytes add up" json "$work/info.json" \
  "sum(f['bytes'] for f in j['frames_detail']) < j['total_bytes'] - j['header_bytes'] - j['connectivity_bytes']"
check "decode" "$hdmc" decode "$work/s.hdmc" "$work/out"
check "decode writes 1.obj ... 20.obj" test -f "$work/out/1.obj" -a -f "$work/out/20.obj" -a ! -f "$work/out/21.obj"
"$hdmc" eval "$work/frames" "$work/out" --json >"$work/eval-dir.json"
"$hdmc" eval "$work/frames" "$work/s.hdmc" --json >"$work/eval-stream.json"
check "eval of decoded OBJs equals encoder's RMS" python3 -c "
import json; a=json.load(open('$work/enc.json')); b=json.load(open('$work/eval-dir.json')); c=json.load(open('$work/eval-stream.json'))
assert abs(a['rms'] - b['rms']) <= 1e-9 * a['rms'] and abs(a['rms'] - c['rms']) <= 1e-12 * a['rms'], (a['rms'], b['rms'], c['rms'])
assert c['bpvf'] > 0 and b['bpvf'] is None"

# Errors: one line on stderr, non-zero exit, no output file.
fails_cleanly() { # DESCRIPTION EXPECTED_OUTPUT COMMAND...
  local d=$1 out=$2; shift 2
  if "$@" >"$work/out.txt" 2>"$work/err.txt"; then bad "$d (exit 0)"; return; fi
  if [ "$(wc -l <"$work/err.txt")" -ne 1 ]; then bad "$d (stderr not one line)"; cat "$work/err.txt"; return; fi
  if [ -n "$out" ] && ls "$out"* >/dev/null 2>&1; then bad "$d (output left: $(ls "$out"*))"; return; fi
  ok "$d"
}
fails_cleanly "encode: missing folder" "$work/x.hdmc" "$hdmc" encode "$work/nope" "$work/x.hdmc"
cp -r "$work/frames" "$work/broken"
sed -i '$d' "$work/broken/7.obj"   # drop a face from frame 7
fails_cleanly "encode: faces differ" "$work/y.hdmc" "$hdmc" encode "$work/broken" "$work/y.hdmc"
grep -q "7.obj" "$work/err.txt" && ok "the error names the first differing file" || bad "the error names the first differing file"
head -c 100 "$work/s.hdmc" >"$work/cut.hdmc"
fails_cleanly "decode: truncated stream" "$work/cutout" "$hdmc" decode "$work/cut.hdmc" "$work/cutout"
fails_cleanly "encode: bad step" "$work/z.hdmc" "$hdmc" encode "$work/frames" "$work/z.hdmc" --step -1
fails_cleanly "unknown option" "" "$hdmc" info "$work/s.hdmc" --frobnicate
for c in sample encode decode info eval rd bench convert compare-iframe simulate-loss bd; do
  "$hdmc" "$c" --help >/dev/null 2>&1 && ok "$c --help" || bad "$c --help"
done

check "rd writes CSV, BD table and plot" "$hdmc" rd "$work/frames" --steps 0.002,0.004,0.008,0.016 --out "$work/rd"
check "rd outputs" test -s "$work/rd/rd.csv" -a -s "$work/rd/bd.md" -a -s "$work/rd/rd.svg"
python3 - "$work/pts.csv" <<'PY'
import sys, math
with open(sys.argv[1], "w") as f:
    f.write("codec,bytes,psnr\n")
    for i, p in enumerate([40, 45, 50, 55, 60]):
        size = 1000 * 2 ** (i * 0.7)
        f.write(f"a,{size:.6f},{p}\nb,{size / 2:.6f},{p}\n")
PY
"$hdmc" bd "$work/pts.csv" --anchors a --json >"$work/bd.json"
check "bd: half the size at every quality is -50 %" python3 -c "
import json; j=json.load(open('$work/bd.json')); s=json.dumps(j)
import re; vals=[float(v) for v in re.findall(r'-?\d+\.\d+', s)]
assert any(abs(v + 50) < 1e-6 for v in vals), s"

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
