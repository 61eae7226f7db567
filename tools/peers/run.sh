#!/usr/bin/env bash
# Peer comparison, measured side by side in one run (issues 5 and 16): the HDMC variants of
# HDMC_VARIANTS in peers.py (paper and best mode, IPP and IBP, ablation variants, the defaults), each
# as the whole mesh-cache .glb of `hdmc convert` (as written and gzipped, decoded by `hdmc decode`;
# a Draco base by npm `draco3d`) and as the bare stream of `hdmc encode` (stream only), against
# gltfpack -cc and -cz
# (npm `gltfpack`, decoded by npm `meshoptimizer`'s MeshoptDecoder) and Draco per frame (Debian
# `draco`: draco_encoder -cl 10 -qp N / draco_decoder), on the shared sequences and the generated
# synthetic-creature (synth.py: 40 000 vertices, large articulated motion); every file as written,
# gzip -9 and brotli -q 11 (Debian `brotli`), the better peer the smallest of all peer variants and
# transports, HDMC in the same transport. Writes RD plots and BD
# tables (with the ablation table) into docs/results/peers/ and the section between
# <!-- peers:begin --> and <!-- peers:end --> of docs/RESULTS.md.
#
# usage: tools/peers/run.sh [--quick] [SEQUENCE ...]     (after building build/hdmc)
#   SEQUENCE: chickenCrossing, pcow, horse-gallop, synthetic-creature (default: all of them);
#   a full run of some of them rewrites the docs section with those only.
#   HDMC=path/to/hdmc   (default build/hdmc)    HDMC_SHARED_DIR=../shared    WORK=build/peers
#   --quick: three points per curve, for a smoke test; does not touch docs/.
#   PEERS_VARIANTS=defaults: only the named HDMC variants (comma-separated labels of HDMC_VARIANTS);
#   like --quick, such a run does not touch docs/.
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
if ! command -v brotli >/dev/null; then
  if [ "$(id -u)" = 0 ]; then
    apt-get install -y --no-install-recommends brotli >/dev/null || { apt-get update >/dev/null && apt-get install -y --no-install-recommends brotli >/dev/null; }
  else
    echo "run.sh: brotli missing: apt-get install brotli" >&2; exit 1
  fi
fi
command -v node >/dev/null || { echo "run.sh: node is required (apt-get install nodejs npm)" >&2; exit 1; }
if [ ! -x "$here/node_modules/.bin/gltfpack" ] || [ ! -d "$here/node_modules/meshoptimizer" ] || [ ! -d "$here/node_modules/draco3d" ]; then
  (cd "$here" && npm ci --no-audit --no-fund --silent)
fi
exec python3 "$here/peers.py" "$@"
