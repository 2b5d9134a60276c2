#!/usr/bin/env bash
# The filter's weights on validation (never on held-out data): catf eval of the default model on
# the training locations' validation split and the Waymo calibration scenes, without the filter
# and with each setting, one JSON line per (set, setting) appended to OUT (default
# docs/experiments/filter_validation.jsonl). Settings: "LAMBDA KINEMATIC TOLERANCE" triples.
#   bash scripts/filter_sweep.sh [OUT] ["10 0 0" "10 3 1" ...]
set -euo pipefail
cd "$(dirname "$0")/.."
catf=${CATF:-build/bin/catf}
out=${1:-docs/experiments/filter_validation.jsonl}
shift || true
settings=("${@:-10 0 0}")
export OMP_WAIT_POLICY=PASSIVE
m=data/manifests
source scripts/eval_line.sh
train=$(training_data)
mkdir -p "$(dirname "$out")"
for set in "val" "waymo"; do
  if [ "$set" = val ]; then data="$train --split val"; name="INTERACTION + NGSIM validation split"
  else data="--data $m/waymo_calibration.txt --split val"; name="Waymo calibration scenes"; fi
  # shellcheck disable=SC2086
  eval_line "$out" "$name" catf_cpu --threads 2 $data
  for s in "${settings[@]}"; do
    read -r lambda kinematic tolerance <<< "$s"
    # shellcheck disable=SC2086
    eval_line "$out" "$name, filter lambda $lambda kinematic $kinematic tolerance $tolerance" catf_cpu --threads 2 $data \
      --filter --lambda "$lambda" --kinematic-weight "$kinematic" --tolerance "$tolerance"
  done
done
