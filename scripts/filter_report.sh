#!/usr/bin/env bash
# The filter on held-out data: catf eval of the default model without and with --filter (its
# default weights, chosen on validation by scripts/filter_sweep.sh) on every held-out set of
# scripts/onboard_report.sh, one JSON line per (set, with/without) in OUT (default
# docs/experiments/filter_heldout.jsonl), and the recorded futures' own r_o per set.
#   bash scripts/filter_report.sh [OUT]
set -euo pipefail
cd "$(dirname "$0")/.."
catf=${CATF:-build/bin/catf}
out=${1:-docs/experiments/filter_heldout.jsonl}
export OMP_WAIT_POLICY=PASSIVE
m=data/manifests
source scripts/eval_line.sh
train=$(training_data)
: > "$out"
run() {  # run NAME ARGS...; the data flags are split on whitespace on purpose
  local name=$1
  shift
  # shellcheck disable=SC2068
  eval_line "$out" "$name" catf_cpu --threads 2 $@
  # shellcheck disable=SC2068
  eval_line "$out" "$name, filtered" catf_cpu --threads 2 $@ --filter
}
run "Waymo scenes (held out)" --data $m/waymo_heldout.txt --split all
run "INTERACTION + NGSIM test split" $train --split test
run "DR_USA_Intersection_EP1 (location held out)" --data $m/DR_USA_Intersection_EP1.txt --split all
run "DR_DEU_Merging_MT (location held out)" --data $m/DR_DEU_Merging_MT.txt --split all
