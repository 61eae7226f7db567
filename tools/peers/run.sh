#!/usr/bin/env bash
# Peer comparison, measured side by side in one run (issue 5): HDMC paper mode (IPP, IBP) against
# gltfpack -cc + gzip -9 (npm `gltfpack`, decoded by npm `meshoptimizer`'s MeshoptDecoder) and
# Draco per frame (Debian `draco`: draco_encoder -cl 10 -qp N / draco_decoder), on the shared
# sequences. Writes RD plots and BD tables into docs/results/peers/ and the section between
# <!-- peers:begin --> and <!-- peers:end --> of docs/RESULTS.md.
#
# usage: tools/peers/run.sh [--quick] [SEQUENCE ...]     (after building build/hdmc)
#   HDMC=path/to/hdmc   (default build/hdmc)    HDMC_SHARED_DIR=../shared    WORK=build/peers
#   --quick: three points per curve, for a smoke test; does not touch docs/.
#   --render: rewrite docs/ from the last run (WORK/peers.json) without measuring.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
cd "$here/../.."
export HDMC=${HDMC:-build/hdmc}
[ -x "$HDMC" ] || { echo "run.sh: $HDMC not found: build first (cmake --build build)" >&2; exit 1; }
"$HDMC" bd --help >/dev/null 2>&1 || { echo "run.sh: $HDMC has no 'bd' command: rebuild it" >&2; exit 1; }
if ! command -v draco_encoder >/dev/null || ! command -v draco_decoder >/dev/null; then
  if [ "$(id -u)" = 0 ]; then
    apt-get install -y --no-install-recommends draco >/dev/null || { apt-get update >/dev/null && apt-get install -y --no-install-recommends draco >/dev/null; }
  else
    echo "run.sh: draco_encoder/draco_decoder missing: apt-get install draco" >&2; exit 1
  fi
fi
command -v node >/dev/null || { echo "run.sh: node is required (apt-get install nodejs npm)" >&2; exit 1; }
if [ ! -x "$here/node_modules/.bin/gltfpack" ] || [ ! -d "$here/node_modules/meshoptimizer" ]; then
  (cd "$here" && npm ci --no-audit --no-fund --silent)
fi
exec python3 "$here/peers.py" "$@"
