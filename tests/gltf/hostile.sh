#!/usr/bin/env bash
# The hostile glTF inputs of issue #15 (tools/fuzz/seeds/hostile.py) through the CLI as a user
# runs it: each `encode`, `decode` and `info` ends within 2 s and 256 MB, either with success
# (valid but unusual input) or with one line on stderr naming the file, a non-zero exit and no
# output left behind. Never a signal.
# usage: tests/gltf/hostile.sh path/to/hdmc
set -euo pipefail
hdmc="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"
root="$(cd "$(dirname "$0")/../.." && pwd)"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
"$hdmc" sample "$tmp/s" --frames 4 --json >/dev/null
"$hdmc" convert "$tmp/s" "$tmp/plain.gltf" --no-compress --json >/dev/null
"$hdmc" convert "$tmp/s" "$tmp/compressed.gltf" --json >/dev/null
mkdir -p "$tmp/set"/{regress-gltf,regress-obj,gltf,obj}
python3 "$root/tools/fuzz/seeds/hostile.py" "$tmp/set" "$tmp/plain.gltf" "$tmp/compressed.gltf" \
    "$root/../shared/data/gltf" >/dev/null

# Runs one command; prints "rc seconds maxrss_kb" (rc < 0: killed by that signal).
run() {
    python3 - "$@" <<'PY'
import resource, subprocess, sys, time
t = time.time()
try:
    p = subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, timeout=10)
    rc = p.returncode
    sys.stderr.write(p.stderr.decode(errors="replace"))
except subprocess.TimeoutExpired:
    rc = 999
print(rc, "%.2f" % (time.time() - t), resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)
PY
}

pass=0 fail=0 slowest=0 largest=0
check() { # NAME FILE OUT CMD...
    local name="$1" file="$2" out="$3"
    shift 3
    rm -rf "$out"
    local res rc secs rss lines
    res="$(run "$@" 2>"$tmp/stderr")"
    read -r rc secs rss <<<"$res"
    lines=$(wc -l <"$tmp/stderr")
    slowest=$(awk -v a="$slowest" -v b="$secs" 'BEGIN { print (b > a ? b : a) }')
    [ "$rss" -gt "$largest" ] && largest=$rss
    local why=""
    if [ "$rc" -lt 0 ] || [ "$rc" -ge 128 ]; then why="crashed or hung (rc $rc)"; fi
    if awk -v s="$secs" 'BEGIN { exit !(s > 2.0) }'; then why="$why took ${secs}s"; fi
    if [ "$rss" -gt 262144 ]; then why="$why used ${rss} KB"; fi
    if [ "$rc" -ne 0 ]; then
        [ "$lines" -eq 1 ] || why="$why stderr has $lines lines"
        grep -qF "$(basename "$file")" "$tmp/stderr" || why="$why message does not name the file"
        [ ! -e "$out" ] || why="$why left $out behind"
    fi
    if [ -n "$why" ]; then
        echo "FAIL $name: $why: $(head -c 300 "$tmp/stderr")"
        fail=$((fail + 1))
    else
        pass=$((pass + 1))
    fi
}

for f in "$tmp"/set/regress-gltf/*; do
    n="$(basename "$f")"
    check "encode $n" "$f" "$tmp/out.glb" "$hdmc" encode "$f" "$tmp/out.glb"
    check "decode $n" "$f" "$tmp/out.glb" "$hdmc" decode "$f" "$tmp/out.glb"
    check "info $n" "$f" "$tmp/none" "$hdmc" info "$f"
done
echo "slowest run ${slowest} s, largest peak ${largest} KB"
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
