#!/usr/bin/env bash
# The untrusted-input suite: crafted files as a service running hdmc on uploads would see them
# (file-system layer, Draco, temporary outputs, memory budget, hangs, eval's complexity, error
# text). Each case file tests/untrusted/cases/*.sh generates its inputs in $work and uses the
# checks of lib.sh. usage: tests/untrusted/run.sh path/to/hdmc
set -uo pipefail
hdmc="$(cd "$(dirname "${1:?usage: run.sh path/to/hdmc}")" && pwd)/$(basename "$1")"
here="$(cd "$(dirname "$0")" && pwd)"
work=$(mktemp -d /tmp/hdmc-untrusted.XXXXXX)
trap 'rm -rf "$work"' EXIT
# shellcheck source=lib.sh
. "$here/lib.sh"
"$hdmc" sample "$work/frames" --frames 6 --rings 6 --segments 8 >/dev/null 2>&1
"$hdmc" convert "$work/frames" "$work/plain.gltf" --no-compress --json >/dev/null 2>&1
"$hdmc" convert "$work/frames" "$work/plain.glb" --no-compress --json >/dev/null 2>&1
[ -s "$work/plain.gltf" ] && [ -s "$work/plain.glb" ] || { echo "FAIL cannot make the inputs"; exit 1; }
for c in "$here"/cases/*.sh; do
  echo "== $(basename "$c")"
  # shellcheck disable=SC1090
  . "$c"
done
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
