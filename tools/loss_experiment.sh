#!/usr/bin/env bash
# Error resilience experiment (issue 7): IPP, IBP and LTR/STR with several LTR periods on the
# shared sequences; file size against mean RMS under random packet loss (0, 1, 5, 10 %,
# averaged over 20 seeds), RMS per frame after a single loss, and the compression cost of each
# LTR period. Rewrites the loss-experiment section of docs/RESULTS.md and docs/results/loss/.
# usage: tools/loss_experiment.sh   (after building; needs ../shared/data/sequences)
set -euo pipefail
cd "$(dirname "$0")/.."
hdmc=${HDMC:-build/hdmc}
shared=${HDMC_SHARED_DIR:-../shared}
work=${HDMC_LOSS_WORK:-build/loss-experiment}
step=0.002
rates=0,0.01,0.05,0.1
trials=20
structures="ipp ibp ltr4 ltr8 ltr16 ltr32"
mkdir -p "$work" docs/results/loss

run() { # sequence structure
  local s=$1 v=$2 opts
  case $v in
    ipp) opts="--structure ipp" ;;
    ibp) opts="--structure ibp" ;;
    ltr*) opts="--structure ltr --ltr-period ${v#ltr}" ;;
  esac
  # shellcheck disable=SC2086
  "$hdmc" encode "$work/$s" "$work/$s-$v.hdmc" --mode paper --step $step $opts --json >"$work/$s-$v-encode.json"
  "$hdmc" info "$work/$s-$v.hdmc" --json >"$work/$s-$v-info.json"
  "$hdmc" simulate-loss "$work/$s-$v.hdmc" --loss-rate $rates --trials $trials --seed 1 \
    --original "$work/$s" --json >"$work/$s-$v-loss.json"
  # A single loss: the first reference frame that is not an LTR frame from a quarter in.
  local t
  t=$(python3 -c 'import json,sys
j=json.load(open(sys.argv[1])); f=j["frames_detail"]; q=len(f)//4
print(next(x["index"] for x in f if x["index"]>=q and x["type"] in ("P","STR")))' "$work/$s-$v-info.json")
  "$hdmc" simulate-loss "$work/$s-$v.hdmc" --drop-frames "$t" --original "$work/$s" --json \
    >"$work/$s-$v-single.json"
  echo "   $s $v done" >&2
}

for s in chickenCrossing pcow horse-gallop; do
  [ -d "$work/$s" ] || tar xJf "$shared/data/sequences/$s.tar.xz" -C "$work"
  echo "== $s" >&2
  # Two structures at a time: the machine has two cores.
  set -- $structures
  while [ $# -gt 0 ]; do
    run "$s" "$1" & a=$!
    b=
    if [ $# -gt 1 ]; then run "$s" "$2" & b=$!; fi
    wait $a
    [ -z "$b" ] || wait $b
    shift $(( $# > 1 ? 2 : 1 ))
  done
done
python3 tools/loss_md.py "$work" docs/RESULTS.md docs/results/loss "$structures"
