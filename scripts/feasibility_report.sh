#!/usr/bin/env bash
# The kinematic and collision rates of the default model's hypotheses before and after the
# filter on every held-out set (issue 35): catf eval --pred-out without and with --filter, then
# scripts/feasibility_sets.py runs catf feasibility on each recording with its tracks (collisions
# need them: eval's features hold 1 s). One JSON line per (set, with/without) in OUT (default
# docs/experiments/feasibility_heldout.jsonl). The two large sets take every 4th sample
# (--stride 40) to keep the predictions' CSV small; the others every sample.
#   bash scripts/feasibility_report.sh [OUT]
set -euo pipefail
cd "$(dirname "$0")/.."
catf=${CATF:-build/bin/catf}
out=${1:-docs/experiments/feasibility_heldout.jsonl}
export OMP_WAIT_POLICY=PASSIVE
m=data/manifests
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
: > "$out"
run() {  # run NAME "MANIFESTS" EVAL-ARGS...
  local name=$1 manifests=$2
  shift 2
  local data=""
  for f in $manifests; do data="$data --data $f"; done
  for filter in "" --filter; do
    echo "feasibility: $name $filter" >&2
    # shellcheck disable=SC2086
    "$catf" eval --model catf_cpu --threads 2 $data "$@" $filter --pred-out "$tmp/pred.csv" > /dev/null 2>&1
    # shellcheck disable=SC2086
    python3 scripts/feasibility_sets.py "$catf" "$tmp/pred.csv" "$name${filter:+, filtered}" $manifests >> "$out"
  done
}
source scripts/eval_line.sh
train=$(training_data | sed 's/--data //g')  # the training locations' manifests, once defined
run "Waymo scenes (held out)" "$m/waymo_heldout.txt" --split all
run "INTERACTION + NGSIM test split (every 4th sample)" "$train" --split test --stride 40
run "DR_USA_Intersection_EP1 (location held out, every 4th sample)" "$m/DR_USA_Intersection_EP1.txt" --split all --stride 40
run "DR_DEU_Merging_MT (location held out)" "$m/DR_DEU_Merging_MT.txt" --split all
cat "$out"
