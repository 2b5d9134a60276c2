#!/usr/bin/env bash
# The recorded futures' own kinematic and collision rates on every held-out set (issue 35's
# target: at most 0.005 each): catf eval --truth-out writes every sample's recorded future, and
# scripts/recorded_feasibility.py checks them as one-hypothesis predictions with catf
# feasibility, recording by recording. One JSON line per set in OUT (default
# docs/experiments/recorded_feasibility.jsonl).
#   bash scripts/recorded_feasibility.sh [OUT]
set -euo pipefail
cd "$(dirname "$0")/.."
catf=${CATF:-build/bin/catf}
out=${1:-docs/experiments/recorded_feasibility.jsonl}
m=data/manifests
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
: > "$out"
run() {  # run NAME "MANIFESTS" EVAL-ARGS...
  local name=$1 manifests=$2 data=""
  shift 2
  for f in $manifests; do data="$data --data $f"; done
  echo "recorded futures: $name" >&2
  # shellcheck disable=SC2086
  "$catf" eval --model cv $data "$@" --truth-out "$tmp/truth.csv" > /dev/null 2>&1
  # shellcheck disable=SC2086
  python3 scripts/recorded_feasibility.py "$catf" "$tmp/truth.csv" "$name" $manifests >> "$out"
}
source scripts/eval_line.sh
train=$(training_data | sed 's/--data //g')
run "Waymo scenes (held out)" "$m/waymo_heldout.txt" --split all
run "INTERACTION + NGSIM test split" "$train" --split test
run "DR_USA_Intersection_EP1 (location held out)" "$m/DR_USA_Intersection_EP1.txt" --split all
run "DR_DEU_Merging_MT (location held out)" "$m/DR_DEU_Merging_MT.txt" --split all
cat "$out"
