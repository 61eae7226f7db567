#!/usr/bin/env bash
# Reproduces the paper's experiment (Fig. 4 and Table 1) on the shared sequences, plus the
# measurements of the points the paper leaves open, and rewrites that part of docs/RESULTS.md.
# usage: tools/paper_experiment.sh   (after building; needs ../shared/data/sequences)
set -euo pipefail
cd "$(dirname "$0")/.."
hdmc=${HDMC:-build/hdmc}
shared=${HDMC_SHARED_DIR:-../shared}
work=build/experiment
steps=0.0005,0.001,0.002,0.004,0.008,0.016
mkdir -p "$work" docs/results
for s in chickenCrossing pcow horse-gallop; do
  [ -d "$work/$s" ] || tar xJf "$shared/data/sequences/$s.tar.xz" -C "$work"
  echo "== $s" >&2
  "$hdmc" rd "$work/$s" --mode paper --steps "$steps" --structures ipp,ibp,hmocc --json \
    --out "docs/results/$s" >"$work/$s-paper.json"
  "$hdmc" rd "$work/$s" --mode paper --steps "$steps" --anchor ipp --json \
    --structures ipp,ipp+indices,ipp+separate,ipp+first,ltr+ltr8,ltr+ltr32 >"$work/$s-ipp.json"
  "$hdmc" rd "$work/$s" --mode paper --steps "$steps" --anchor ipp+indices --json \
    --structures ipp+indices,ipp+indices+separate >"$work/$s-indices.json"
  "$hdmc" rd "$work/$s" --mode paper --steps "$steps" --anchor ibp --json \
    --structures ibp,ibp+distance,ibp+b2,ibp+b3,ibp+b3+distance >"$work/$s-ibp.json"
done
python3 tools/results_md.py "$work" docs/RESULTS.md
