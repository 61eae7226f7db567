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
for c in encode decode info eval rd bench convert compare-iframe simulate-loss; do
  # Into a file: grep -q quits at its match, and pipefail would count the writer's SIGPIPE.
  "$hdmc" "$c" --help >"$work/help.txt" 2>&1
  grep -q -- "--max-memory BYTES" "$work/help.txt" && ok "$c --help: --max-memory" ||
    bad "$c --help: --max-memory"
done
"$hdmc" encode "$work/frames" "$work/mm.hdmc" --step 0.004 --max-memory 64M --json >/dev/null 2>&1 &&
  cmp -s "$work/mm.hdmc" "$work/s.hdmc" && ok "encode --max-memory 64M: the same stream" ||
  bad "encode --max-memory 64M: the same stream"
"$hdmc" decode "$work/s.hdmc" "$work/mm-out" --max-memory 0 --json >/dev/null 2>&1 &&
  cmp -s "$work/mm-out/20.obj" "$work/out/20.obj" && ok "decode --max-memory 0 (no limit)" ||
  bad "decode --max-memory 0 (no limit)"

# Rate control: --rms, --bitrate and --size choose the step. Each target must be met by the
# file written (measured by eval/info, not by the search's report), and the search must be
# tight: the step it reports as missing the target (coarser for --rms, finer for a size) is
# within 0.6 % of the chosen one and does miss it. (Not "any step 5 % past": error and size are
# only nearly monotone in the step, e.g. best mode's RMS on the sample dips from step 0.00595 to
# 0.006.)
missed() { python3 -c "import json; print(repr(json.load(open('$1'))['rate_control']['missed_step']))"; }
field() { sed -n "s/^  \"$2\": \([^,]*\),\{0,1\}\$/\1/p" "$1"; } # FILE KEY: a top-level JSON number
rate_rms() { # NAME RMS [ENCODE OPTIONS...]
  local n=$1 r=$2 d="encode --rms $2${3:+ ${*:3}}"; shift 2
  if ! "$hdmc" encode "$work/frames" "$work/$n.hdmc" --rms "$r" "$@" --json >"$work/$n.json" 2>"$work/err.txt"; then
    bad "$d (exit)"; cat "$work/err.txt"; return
  fi
  "$hdmc" eval "$work/frames" "$work/$n.hdmc" --json >"$work/$n-eval.json"
  "$hdmc" info "$work/$n.hdmc" --json >"$work/$n-info.json"
  "$hdmc" encode "$work/frames" "$work/$n-coarser.hdmc" --step "$(missed "$work/$n.json")" \
    "$@" --json >"$work/$n-coarser.json" 2>/dev/null
  check "$d: met, the bracket's other end misses it, the report is the file's" python3 -c "
import json; l=lambda f: json.load(open('$work/$n' + f + '.json'))
e, v, i, c = l(''), l('-eval'), l('-info'), l('-coarser'); rc = e['rate_control']
assert v['rms'] <= $r, ('file', v['rms'])
assert c['rms'] > $r, ('coarser step', c['step'], c['rms'])
assert rc['target'] == 'rms' and rc['value'] == $r and 1 < rc['trials'] <= 30, rc
assert rc['step'] < rc['missed_step'] <= rc['step'] * 1.006, rc
assert rc['step'] == e['step'] == i['step'] and rc['bytes'] == e['bytes'] == i['total_bytes'], (rc, i)
assert abs(rc['rms'] - v['rms']) <= 1e-12 * v['rms'] and rc['missed_step'] > rc['step'], (rc, v)"
}
rate_rms rms1 0.003
rate_rms rms2 0.002 --mode best --structure ibp
rate_rms rms3 0.01 --structure ltr --predictor first
check "encode --rms keeps the other options" grep -q '"mode": "best"' "$work/rms2-info.json"
check "encode --rms keeps the structure" grep -q '"structure": "ibp"' "$work/rms2-info.json"
rate_size() { # NAME OPTION VALUE QUANTITY [ENCODE OPTIONS...]; QUANTITY: bpvf or bytes
  local n=$1 opt=$2 v=$3 q=$4 d="encode --$2 $3${5:+ ${*:5}}"; shift 4
  if ! "$hdmc" encode "$work/frames" "$work/$n.hdmc" "--$opt" "$v" "$@" --json >"$work/$n.json" 2>"$work/err.txt"; then
    bad "$d (exit)"; cat "$work/err.txt"; return
  fi
  "$hdmc" info "$work/$n.hdmc" --json >"$work/$n-info.json"
  "$hdmc" encode "$work/frames" "$work/$n-finer.hdmc" --step "$(missed "$work/$n.json")" \
    "$@" --json >"$work/$n-finer.json" 2>/dev/null
  check "$d: met, the bracket's other end misses it" python3 -c "
import json; l=lambda f: json.load(open('$work/$n' + f + '.json'))
i, f, rc = l('-info'), l('-finer'), l('')['rate_control']; i['bytes'] = i['total_bytes']
assert rc['step'] / 1.006 <= rc['missed_step'] < rc['step'], rc
assert i['$q'] <= $v and i['total_bytes'] == $(stat -c %s "$work/$n.hdmc"), ('file', i['$q'])
assert f['$q'] > $v, ('finer step', f['step'], f['$q'])"
}
rate_size bitrate1 bitrate 4 bpvf
rate_size bitrate2 bitrate 6.5 bpvf --mode best --structure hmocc
size_target=$(( $(field "$work/enc.json" bytes) * 7 / 10 )) # 70 % of the step-0.004 IBP stream
rate_size size1 size "$size_target" bytes --structure ibp
rate_size size2 size "$size_target" bytes --mode best --structure base
"$hdmc" encode "$work/frames" "$work/text.hdmc" --size "$size_target" >"$work/text.txt" 2>"$work/err.txt"
check "encode --size prints the search's summary" grep -q "^rate control: --size $size_target met at step" "$work/text.txt"
check "encode --size shows its progress" grep -q "^rate control [0-9]*/[0-9]* in" "$work/err.txt"

# glTF: the same search over whole-file encodes (RMS of what a player shows, size of the file).
"$hdmc" convert "$work/frames" "$work/plain.glb" --no-compress >/dev/null 2>&1
"$hdmc" encode "$work/plain.glb" "$work/rc.glb" --rms 0.003 --structure ipp --json >"$work/rc-glb.json" 2>/dev/null
"$hdmc" encode "$work/plain.glb" "$work/rc-coarser.glb" --structure ipp --json \
  --step "$(missed "$work/rc-glb.json")" >"$work/rc-glb-coarser.json" 2>/dev/null
glb_size=$(( $(field "$work/rc-glb.json" out_bytes) * 11 / 10 ))
"$hdmc" convert "$work/frames" "$work/rc-conv.glb" --size "$glb_size" --json >"$work/rc-conv.json" 2>/dev/null
check "glTF encode --rms: met, the bracket's other end misses it" python3 -c "
import json; j=json.load(open('$work/rc-glb.json')); c=json.load(open('$work/rc-glb-coarser.json'))
assert j['rms'] <= 0.003 and j['out_bytes'] == $(stat -c %s "$work/rc.glb" 2>/dev/null || echo -1), j
s = j['primitives'][0]['step']; m = j['rate_control']['missed_step']
assert j['rate_control']['step'] == s and s < m <= 1.006 * s and c['primitives'][0]['step'] == m, (j, c)
assert c['rms'] > 0.003, c"
check "convert --size: met, reported" python3 -c "
import json; j=json.load(open('$work/rc-conv.json')); rc=j['rate_control']
assert j['out_bytes'] == $(stat -c %s "$work/rc-conv.glb" 2>/dev/null || echo -1) <= $glb_size, j
assert rc['target'] == 'size' and rc['bytes'] == j['out_bytes'], rc"

# glTF eval: positions over base + targets and the angle of NORMAL targets, on the definition
# `hdmc encode` reports them with (gltf::degrees_between, shown = base + delta).
"$hdmc" convert "$work/frames" "$work/n-plain.glb" --no-compress --with-normals >/dev/null 2>&1
"$hdmc" encode "$work/n-plain.glb" "$work/n-raw.glb" --raw-base --json >"$work/n-raw-enc.json" 2>/dev/null
"$hdmc" encode "$work/n-plain.glb" "$work/n-enc.glb" --json >"$work/n-enc.json" 2>/dev/null
"$hdmc" encode "$work/n-plain.glb" "$work/n-draco.glb" --no-meshopt --json >"$work/n-draco-enc.json" 2>/dev/null
"$hdmc" encode "$work/n-plain.glb" "$work/n-drop.glb" --normals drop --json >/dev/null 2>&1
cp "$work/n-enc.glb" "$work/n-enc.bin" # recognised by content, not by name
for e in self:n-plain.glb raw:n-raw.glb enc:n-enc.glb draco:n-draco.glb bin:n-enc.bin drop:n-drop.glb; do
  "$hdmc" eval "$work/n-plain.glb" "$work/${e#*:}" --json >"$work/n-${e%%:*}-eval.json" 2>"$work/err.txt" ||
    { bad "glTF eval against ${e#*:}"; cat "$work/err.txt"; }
done
check "glTF eval of a file against itself: 0 error, 0 degrees" json "$work/n-self-eval.json" \
  "j['rms'] == 0 and j['max_error'] == 0 and j['mean_degrees'] == 0 and j['max_degrees'] == 0 and j['primitives'][0]['normals']['samples'] == 20 * j['primitives'][0]['vertices'] and j['primitives'][0]['vertex_order'] == 'same'"
check "glTF eval of a --raw-base encode: encode's figures (frame 0 exact, so the same maxima)" python3 -c "
import json; l=lambda f: json.load(open('$work/' + f + '.json'))
e, v = l('n-raw-enc'), l('n-raw-eval'); p, q = e['primitives'][0], v['primitives'][0]
a = p['attributes'][0]; n = q['normals']; T = q['targets']
assert a['attribute'] == 'NORMAL' and not a['dropped'] and q['vertex_order'] == 'same', (a, q)
assert n['max_degrees'] > 0 and abs(n['max_degrees'] - a['max_degrees']) <= 1e-4, (n, a)
# encode's mean is over the targets; eval's also counts frame 0, where the angle is 0
assert abs(n['mean_degrees'] * (T + 1) / T - a['mean_degrees']) <= 1e-4, (n, a)
assert abs(q['max_error'] - p['max_error']) <= 1e-6 * p['max_error'], (q, p)"
check "glTF eval of the default encode (a base of its own in cache order, NORMAL with meshopt): vertices matched, encode's figures" python3 -c "
import json; l=lambda f: json.load(open('$work/' + f + '.json'))
e, v = l('n-enc'), l('n-enc-eval'); p, q = e['primitives'][0], v['primitives'][0]
a = p['attributes'][0]; n = q['normals']
assert not p['stream_base'] and not p['draco_base'] and q['vertex_order'] == 'matched', (p, q)
assert 0 < n['mean_degrees'] <= n['max_degrees'] <= a['max_degrees'] + 1e-4, (n, a)
assert abs(q['max_error'] - p['max_error']) <= 1e-6 * p['max_error'], (q, p)"
check "glTF eval of a --no-meshopt encode (Draco base): vertices matched, within encode's bounds" python3 -c "
import json; l=lambda f: json.load(open('$work/' + f + '.json'))
e, v, b = l('n-draco-enc'), l('n-draco-eval'), l('n-bin-eval'); p, q = e['primitives'][0], v['primitives'][0]
a = p['attributes'][0]; n = q['normals']
assert p['draco_base'] and q['vertex_order'] == 'matched', (p, q)
assert 0 < n['mean_degrees'] <= n['max_degrees'] <= a['max_degrees'] + 1e-4, (n, a)
assert 0 < q['max_error'] <= p['max_error'] * (1 + 1e-6), (q, p)
assert v['mean_degrees'] == n['mean_degrees'] and v['max_degrees'] == n['max_degrees'], v
assert b['primitives'] == l('n-enc-eval')['primitives'], 'a renamed file measures differently'"
check "glTF eval of --normals drop: the base's normals shown, far worse than coded" python3 -c "
import json; d=json.load(open('$work/n-drop-eval.json')); r=json.load(open('$work/n-raw-eval.json'))
n = d['primitives'][0]['normals']
assert not n['decoded_targets'] and n['mean_degrees'] > 10 * r['mean_degrees'], (n, r['mean_degrees'])"
"$hdmc" eval "$work/n-plain.glb" "$work/n-enc.glb" >"$work/n-eval.txt"
check "glTF eval prints the angle" grep -q "NORMAL angle mean [0-9.]*, max [0-9.]* degrees" "$work/n-eval.txt"
"$hdmc" info "$work/n-enc.glb" --json >"$work/n-info.json"
check "info: each NORMAL stream's step and bytes, no error it cannot know" json "$work/n-info.json" \
  "[(a['attribute'], a['step']) for a in j['primitives'][0]['attributes']] == [('NORMAL', 1 / 128)] and j['primitives'][0]['attributes'][0]['bytes'] > 0 and 'max_degrees' not in j['primitives'][0]['attributes'][0]"
"$hdmc" info "$work/n-enc.glb" >"$work/n-info.txt"
check "info: the NORMAL row shows its step" grep -q "+ NORMAL targets  *0.007812 " "$work/n-info.txt"
"$hdmc" info "$work/n-enc.glb" --help >"$work/help.txt" 2>&1
check "info --help on glTF points to eval for the angular error" grep -q "angular error (degrees): see hdmc eval" "$work/help.txt"
"$hdmc" eval --help >"$work/help.txt" 2>&1
check "eval --help describes the glTF angle" grep -q "mean and max degrees" "$work/help.txt"
# A real file whose Draco base splits vertices (three.js Horse: 796 -> 799 points); skipped
# without the shared data.
horse=/work/shared/data/gltf/Horse.glb
if [ -f "$horse" ]; then
  "$hdmc" encode "$horse" "$work/horse.glb" --no-meshopt --json >"$work/horse-enc.json" 2>/dev/null
  "$hdmc" eval "$horse" "$work/horse.glb" --json >"$work/horse-eval.json" 2>"$work/err.txt"
  check "glTF eval of a Draco base that split vertices: every point matched, encode's maximum" python3 -c "
import json; e=json.load(open('$work/horse-enc.json'))['primitives'][0]; v=json.load(open('$work/horse-eval.json'))['primitives'][0]
assert v['vertex_order'] == 'matched' and v['vertices'] == e['vertices'] > v['original_vertices'], (v, e)
assert abs(v['max_error'] - e['max_error']) <= 1e-6 * e['max_error'], (v['max_error'], e['max_error'])"
else
  echo "skip glTF eval of a split Draco base ($horse absent)"
fi
fails_cleanly "eval: glTF against an OBJ folder" "" "$hdmc" eval "$work/n-plain.glb" "$work/frames"
"$hdmc" sample "$work/frames8" --frames 20 --rings 8 --segments 12 >/dev/null
"$hdmc" convert "$work/frames8" "$work/n8.glb" --no-compress --with-normals >/dev/null 2>&1
fails_cleanly "eval: glTF primitives of other vertex counts" "" "$hdmc" eval "$work/n-plain.glb" "$work/n8.glb"
grep -q "vertices, the original has" "$work/err.txt" && ok "the error gives both counts" || bad "the error gives both counts"

# Rate-control errors (with --json, so the error is the only line on stderr).
fails_cleanly "encode: --rms with --step" "$work/e1.hdmc" "$hdmc" encode "$work/frames" "$work/e1.hdmc" --rms 0.01 --step 0.01
grep -q "mutually exclusive" "$work/err.txt" && ok "the error says why" || bad "the error says why"
fails_cleanly "encode: --rms with --size" "$work/e2.hdmc" "$hdmc" encode "$work/frames" "$work/e2.hdmc" --rms 0.01 --size 1000
fails_cleanly "encode: --bitrate with --size" "$work/e2.hdmc" "$hdmc" encode "$work/frames" "$work/e2.hdmc" --bitrate 2 --size 1000
fails_cleanly "encode: --rms 0" "$work/e3.hdmc" "$hdmc" encode "$work/frames" "$work/e3.hdmc" --rms 0
fails_cleanly "encode: --rms -1" "$work/e3.hdmc" "$hdmc" encode "$work/frames" "$work/e3.hdmc" --rms -1
fails_cleanly "encode: --bitrate 0" "$work/e3.hdmc" "$hdmc" encode "$work/frames" "$work/e3.hdmc" --bitrate 0
fails_cleanly "encode: --size abc" "$work/e3.hdmc" "$hdmc" encode "$work/frames" "$work/e3.hdmc" --size abc
fails_cleanly "encode: --size below the smallest stream" "$work/e4.hdmc" "$hdmc" encode "$work/frames" "$work/e4.hdmc" --size 10 --json
grep -q "cannot be met" "$work/err.txt" && ok "the error says the target cannot be met" || bad "the error says the target cannot be met"
fails_cleanly "encode: --bitrate below the smallest stream" "$work/e4.hdmc" "$hdmc" encode "$work/frames" "$work/e4.hdmc" --bitrate 0.001 --json
fails_cleanly "encode: --rms below float32 precision" "$work/e5.hdmc" "$hdmc" encode "$work/frames" "$work/e5.hdmc" --rms 1e-15 --mode best --json
fails_cleanly "convert: --rms with --no-compress" "$work/e6.glb" "$hdmc" convert "$work/frames" "$work/e6.glb" --rms 0.01 --no-compress
fails_cleanly "glTF encode: --size below the smallest file" "$work/e7.glb" "$hdmc" encode "$work/plain.glb" "$work/e7.glb" --size 100 --json
fails_cleanly "glTF encode: --rms with --step" "$work/e8.glb" "$hdmc" encode "$work/plain.glb" "$work/e8.glb" --rms 0.01 --step 0.01
"$hdmc" encode --help >"$work/help.txt" 2>&1
check "encode --help describes rate control" grep -q -- "--rms R" "$work/help.txt"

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
