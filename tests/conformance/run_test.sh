#!/usr/bin/env bash
# ctest "conformance": libhdmc reproduces every entry of the suite, a second decoder's outputs
# are checked through --outputs, and every way the check can fail does fail (a flipped bit in
# frames or triangles, a missing file, a wrong error code, a tolerance entry beyond its
# tolerance, a damaged suite). The digests are cross-checked with an independent SHA-256
# (Python's hashlib) and the FIPS 180-4 test vectors.
# usage: tests/conformance/run_test.sh path/to/hdmc
set -uo pipefail
hdmc=${1:?usage: run_test.sh path/to/hdmc}
suite=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d /tmp/hdmc-conformance.XXXXXX)
trap 'rm -rf "$work"' EXIT
passed=0 failed=0
ok() { echo "ok   $1"; passed=$((passed + 1)); }
bad() { echo "FAIL $1"; failed=$((failed + 1)); }
check() { local d=$1; shift; if "$@" >"$work/log" 2>&1; then ok "$d"; else bad "$d"; cat "$work/log"; fi; }
# fails DESCRIPTION PATTERN COMMAND...: exit 1 (a failed check, not a usage error) and PATTERN
# in the output.
fails() {
  local d=$1 pattern=$2; shift 2
  "$@" >"$work/log" 2>&1
  local rc=$?
  if [ $rc -ne 1 ]; then bad "$d (exit $rc, expected 1)"; cat "$work/log"; return; fi
  if ! grep -q -- "$pattern" "$work/log"; then bad "$d (no '$pattern' in the output)"; cat "$work/log"; return; fi
  ok "$d"
}
entries=$(python3 -c "import json; print(len(json.load(open('$suite/manifest.json'))['entries']))")

# libhdmc passes the suite.
check "libhdmc passes all $entries entries" "$hdmc" conformance "$suite"
"$hdmc" conformance "$suite" --json >"$work/all.json"
check "--json: every entry passed, none failed" python3 -c "
import json; j=json.load(open('$work/all.json')); e=j['entries']
assert len(e) == $entries and j['passed'] == $entries and j['failed'] == 0
assert all(x['pass'] for x in e)
assert all(x['frames'] == 'exact' for x in e if x['expect'] == 'ok')
assert sum(x.get('coefficients') == 'exact' for x in e) == sum('coefficients_sha256' in x for x in json.load(open('$suite/manifest.json'))['entries']) > 0"

# SHA-256: FIPS 180-4 vectors, and the manifest's digests (hashlib at generation) reproduced by
# hashing libhdmc's output files here with hashlib again.
printf abc >"$work/abc"
printf abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq >"$work/448"
python3 -c "open('$work/million', 'w').write('a' * 1000000)"
check "SHA-256 of 'abc'" bash -c "'$hdmc' conformance --hash '$work/abc' | grep -q '^ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad '"
check "SHA-256 of the 448-bit message" bash -c "'$hdmc' conformance --hash '$work/448' | grep -q '^248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1 '"
check "SHA-256 of a million 'a'" bash -c "'$hdmc' conformance --hash '$work/million' | grep -q '^cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0 '"
check "--write-outputs" "$hdmc" conformance "$suite" --write-outputs "$work/out"
check "the written outputs hash (hashlib) to the manifest's digests" python3 -c "
import hashlib, json, os
m = json.load(open('$suite/manifest.json'))
for e in m['entries']:
    base = os.path.join('$work/out', e['name'])
    if e['expect'] != 'ok':
        assert open(base + '.err').read().strip() == e['expect'], e['name']
        continue
    f = open(base + '.f32', 'rb').read()
    assert len(f) == e['frames'] * e['vertices'] * 12, e['name']
    assert hashlib.sha256(f).hexdigest() == e['frames_sha256'], e['name']
    if e['triangles']:
        t = open(base + '.tri', 'rb').read()
        assert len(t) == e['triangles'] * 12 and hashlib.sha256(t).hexdigest() == e['triangles_sha256'], e['name']
    else:
        assert e['triangles_sha256'] == 'none' and not os.path.exists(base + '.tri'), e['name']"

# A second decoder's outputs: the correct ones pass ...
check "--outputs: libhdmc's own files pass" "$hdmc" conformance "$suite" --outputs "$work/out"
# ... and every kind of wrong output fails, naming the entry.
flip() { python3 -c "
import sys; p, at = sys.argv[1], int(sys.argv[2]); b = bytearray(open(p, 'rb').read()); b[at] ^= 1; open(p, 'wb').write(b)" "$@"; }
cp -r "$work/out" "$work/bad"
flip "$work/bad/golden-v1-ipp.f32" 100  # one low mantissa bit of one coordinate
fails "--outputs: one flipped bit in the frames fails" "FAIL golden-v1-ipp .*frames mismatch" \
  "$hdmc" conformance "$suite" --outputs "$work/bad"
fails "--outputs: ... and the other entries still pass" "$((entries - 1)) of $entries entries pass" \
  "$hdmc" conformance "$suite" --outputs "$work/bad"
cp "$work/out/golden-v1-ipp.f32" "$work/bad/"
flip "$work/bad/v3-best-messy-all.tri" 13
fails "--outputs: one flipped bit in the triangles fails" "FAIL v3-best-messy-all .*triangles mismatch" \
  "$hdmc" conformance "$suite" --outputs "$work/bad"
cp "$work/out/v3-best-messy-all.tri" "$work/bad/"
# Version-4 paper streams: the float output may differ within a tolerance, the coefficient
# frames (NAME.f64) may not.
flip "$work/bad/golden-v4-ipp.f64" 8  # the lowest mantissa bit of one coefficient
fails "--outputs: one flipped bit in a version-4 stream's coefficients fails" \
  "FAIL golden-v4-ipp .*coefficients sha256 differs" "$hdmc" conformance "$suite" --outputs "$work/bad"
rm "$work/bad/golden-v4-ipp.f64"
fails "--outputs: missing coefficients fail" "FAIL golden-v4-ipp .*no golden-v4-ipp.f64" \
  "$hdmc" conformance "$suite" --outputs "$work/bad"
cp "$work/out/golden-v4-ipp.f64" "$work/bad/"
rm "$work/bad/v2-best-base.tri"
fails "--outputs: a missing triangle file fails" "FAIL v2-best-base .*triangles missing" \
  "$hdmc" conformance "$suite" --outputs "$work/bad"
cp "$work/out/v2-best-base.tri" "$work/bad/"
head -c 100 "$work/out/v3-best-ipp-all.f32" >"$work/bad/v3-best-ipp-all.f32"
fails "--outputs: truncated frames fail" "FAIL v3-best-ipp-all .*wrong size" \
  "$hdmc" conformance "$suite" --outputs "$work/bad"
cp "$work/out/v3-best-ipp-all.f32" "$work/bad/"
echo HDMC_ERROR_CORRUPT >"$work/bad/damaged-packet-crc.err"
fails "--outputs: the wrong error code fails" "FAIL damaged-packet-crc .*expected HDMC_ERROR_CHECKSUM" \
  "$hdmc" conformance "$suite" --outputs "$work/bad"
rm "$work/bad/damaged-packet-crc.err"
cp "$work/out/golden-v1-ipp.f32" "$work/bad/damaged-packet-crc.f32"
fails "--outputs: decoding a damaged stream fails" "FAIL damaged-packet-crc .*must be rejected" \
  "$hdmc" conformance "$suite" --outputs "$work/bad"
rm "$work/bad/damaged-packet-crc.f32"
fails "--outputs: no output at all fails" "FAIL damaged-packet-crc .*neither" \
  "$hdmc" conformance "$suite" --outputs "$work/bad"
cp "$work/out/damaged-packet-crc.err" "$work/bad/"
echo HDMC_ERROR_CHECKSUM >"$work/bad/v1-paper-jumps-ipp.err"
fails "--outputs: both frames and an error fails" "FAIL v1-paper-jumps-ipp .*both exist" \
  "$hdmc" conformance "$suite" --outputs "$work/bad"
rm "$work/bad/v1-paper-jumps-ipp.f32" "$work/bad/v1-paper-jumps-ipp.tri"
fails "--outputs: rejecting a valid stream fails" "FAIL v1-paper-jumps-ipp .*expected a decode" \
  "$hdmc" conformance "$suite" --outputs "$work/bad"

# libhdmc against a damaged suite: a changed digest, a swapped stream.
mkdir "$work/s1"
cp -r "$suite/streams" "$work/s1/"
ln -s "$suite/../golden" "$work/golden"
python3 - "$suite/manifest.json" "$work/s1/manifest.json" <<'EOF'
import json, sys
m = json.load(open(sys.argv[1]))
for e in m['entries']:
    if e['name'] == 'v3-best-hmocc-all':
        d = e['frames_sha256']
        e['frames_sha256'] = ('0' if d[0] != '0' else '1') + d[1:]
json.dump(m, open(sys.argv[2], 'w'))
EOF
fails "a wrong digest in the manifest fails" "FAIL v3-best-hmocc-all .*frames mismatch" \
  "$hdmc" conformance "$work/s1"
cp "$suite/manifest.json" "$work/s1/"
cp "$suite/streams/v3-best-ipp-contexts.hdmc" "$work/s1/streams/v3-best-ipp-traversal.hdmc"
fails "a stream that is not the manifest's fails" "FAIL v3-best-ipp-traversal" \
  "$hdmc" conformance "$work/s1"
cp "$suite/streams/v3-best-ipp-traversal.hdmc" "$work/s1/streams/"
check "the copied suite passes again" "$hdmc" conformance "$work/s1"

# The tolerance comparison (for a paper-mode version whose float output may differ between
# implementations by rounding): one entry made a tolerance entry with its reference frames.
mkdir "$work/s1/reference"
cp "$work/out/v1-paper-long-ltr8-first-order.f32" "$work/s1/reference/"
python3 - "$suite/manifest.json" "$work/s1/manifest.json" <<'EOF'
import json, sys
m = json.load(open(sys.argv[1]))
for e in m['entries']:
    if e['name'] == 'v1-paper-long-ltr8-first-order':
        e.update(frames_compare='tolerance', tolerance=1e-4,
                 frames_reference='reference/v1-paper-long-ltr8-first-order.f32')
json.dump(m, open(sys.argv[2], 'w'))
EOF
cp -r "$work/out" "$work/tol"
nudge() { python3 -c "
import struct, sys
p, at, d = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
b = bytearray(open(p, 'rb').read()); v = struct.unpack_from('<f', b, 4 * at)[0]
struct.pack_into('<f', b, 4 * at, v + d); open(p, 'wb').write(b)" "$@"; }
check "tolerance entry: the exact output passes" "$hdmc" conformance "$work/s1" --outputs "$work/tol"
nudge "$work/tol/v1-paper-long-ltr8-first-order.f32" 500 5e-5
check "tolerance entry: an output within the tolerance passes" \
  bash -c "'$hdmc' conformance '$work/s1' --outputs '$work/tol' | grep -q 'PASS v1-paper-long-ltr8-first-order .*within tolerance'"
nudge "$work/tol/v1-paper-long-ltr8-first-order.f32" 501 2e-4
fails "tolerance entry: an output beyond the tolerance fails" \
  "FAIL v1-paper-long-ltr8-first-order .*beyond tolerance" "$hdmc" conformance "$work/s1" --outputs "$work/tol"
python3 -c "
import struct; p = '$work/tol/v1-paper-long-ltr8-first-order.f32'
b = bytearray(open('$work/out/v1-paper-long-ltr8-first-order.f32', 'rb').read())
struct.pack_into('<f', b, 0, float('nan')); open(p, 'wb').write(b)"
fails "tolerance entry: a NaN fails" "FAIL v1-paper-long-ltr8-first-order .*beyond tolerance" \
  "$hdmc" conformance "$work/s1" --outputs "$work/tol"
flip "$work/s1/reference/v1-paper-long-ltr8-first-order.f32" 8
fails "tolerance entry: a reference that is not the manifest's fails" \
  "FAIL v1-paper-long-ltr8-first-order .*does not have" "$hdmc" conformance "$work/s1" --outputs "$work/tol"

# Bad input: one line, exit 2 for usage, 1 for data.
oneline() { # DESCRIPTION EXIT COMMAND...
  local d=$1 want=$2; shift 2
  "$@" >"$work/o" 2>"$work/e"
  local rc=$?
  if [ $rc -ne "$want" ] || [ "$(wc -l <"$work/e")" -ne 1 ]; then bad "$d (exit $rc)"; cat "$work/e"; return; fi
  ok "$d"
}
oneline "no DIR" 2 "$hdmc" conformance
oneline "unknown option" 2 "$hdmc" conformance "$suite" --frobnicate
oneline "--outputs and --write-outputs" 2 "$hdmc" conformance "$suite" --outputs "$work/out" --write-outputs "$work/x"
oneline "missing suite" 1 "$hdmc" conformance "$work/nonexistent"
oneline "missing --outputs folder" 1 "$hdmc" conformance "$suite" --outputs "$work/nonexistent"
oneline "unknown --entry" 1 "$hdmc" conformance "$suite" --entry no-such-entry
mkdir "$work/s2"
echo '{"entries": [{"name": "x", "file": "x.hdmc", "expect": "ok"}]}' >"$work/s2/manifest.json"
oneline "manifest entry without digests" 1 "$hdmc" conformance "$work/s2"
echo '{"entries": [' >"$work/s2/manifest.json"
oneline "manifest that is not JSON" 1 "$hdmc" conformance "$work/s2"
check "--help" "$hdmc" conformance --help

echo "conformance test: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
