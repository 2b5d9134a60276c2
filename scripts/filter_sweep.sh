#!/usr/bin/env bash
# The filter's weights on validation (never on held-out data): catf eval of the default model on
# the training locations' validation split, the Waymo calibration scenes and 4,000 samples of a
# synthetic town (seed 7: neither the model's training nor catf demo's town), without the filter
# and with each setting, one JSON line per (set, setting) appended to OUT (default
# docs/experiments/filter_validation.jsonl). Settings: "LAMBDA KINEMATIC TOLERANCE [PROTECT
# [COLLISION [SNAP]]]" (--protect-first, default 0; --collision-weight, default 0; --snap, default 0).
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
for set in "val" "waymo" "town"; do
  if [ "$set" = val ]; then data="$train --split val"; name="INTERACTION + NGSIM validation split"
  elif [ "$set" = waymo ]; then data="--data $m/waymo_calibration.txt --split val"; name="Waymo calibration scenes"
  else data="--town-seed 7 --split all --max-samples 4000"; name="synthetic town seed 7"; fi
  # shellcheck disable=SC2086
  eval_line "$out" "$name" catf_cpu --threads 2 $data
  for s in "${settings[@]}"; do
    read -r lambda kinematic tolerance protect collision snap <<< "$s"
    protect=${protect:-0}
    collision=${collision:-0}
    snap=${snap:-0}
    label="filter lambda $lambda kinematic $kinematic tolerance $tolerance"
    [ "$protect" = 0 ] || label="$label protect-first $protect"
    [ "$collision" = 0 ] || label="$label collision $collision"
    [ "$snap" = 0 ] || label="$label snap $snap"
    # shellcheck disable=SC2086
    eval_line "$out" "$name, $label" catf_cpu --threads 2 $data \
      --filter --lambda "$lambda" --kinematic-weight "$kinematic" --tolerance "$tolerance" --protect-first "$protect" \
      --collision-weight "$collision" --snap "$snap"
  done
done
