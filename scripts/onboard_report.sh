#!/usr/bin/env bash
# Moving, parked and parked-off-map agents: models against constant velocity on every sample
# (1 s history, 5 s future) of each held-out data set, and the INTERACTION benchmark's horizon
# (3 s) on the training locations' test split; one JSON line per (data set, model) in OUT.jsonl,
# then the markdown tables of scripts/onboard_report.py in OUT.md.
#   bash scripts/onboard_report.sh [OUT] [MODEL...]   # defaults: docs/onboard, the bundled model
# The data sets: the Waymo scenes never calibrated on (data/manifests/waymo_heldout.txt), the
# training locations' test split (whole recordings never trained on), DR_USA_Intersection_EP1
# and DR_DEU_Merging_MT (locations never trained on), and the held-out Waymo scenes again with
# 5 cm of position jitter and 5 % heading flips (scripts/perturb_tracks.py, into a temporary folder).
set -euo pipefail
cd "$(dirname "$0")/.."
catf=${CATF:-build/bin/catf}
out=${1:-docs/onboard}
shift || true
models=("${@:-catf_cpu}")
export OMP_WAIT_POLICY=PASSIVE
m=data/manifests
tmp=$(mktemp)
source scripts/eval_line.sh
train=$(training_data)
run() {  # run NAME MODEL ARGS...; the data flags are split on whitespace on purpose
  local name=$1 model=$2
  shift 2
  # shellcheck disable=SC2068
  eval_line "$tmp" "$name" "$model" --threads 2 $@
}
perturbed=$(mktemp -d)
trap 'rm -f "$tmp"; rm -rf "$perturbed"' EXIT
grep -v '^#' $m/waymo_heldout.txt | while read -r map tracks; do
  name=$(basename "$tracks" .csv.gz)
  python3 scripts/perturb_tracks.py "$m/$tracks" "$perturbed/$name.csv" --drop 0
  echo "$(realpath "$m/$map") $name.csv"
done > "$perturbed/manifest.txt"
for model in "${models[@]}" cv; do
  run "Waymo scenes (held out)" "$model" --data $m/waymo_heldout.txt --split all
  run "INTERACTION + NGSIM test split" "$model" $train --split test
  run "DR_USA_Intersection_EP1 (location held out)" "$model" --data $m/DR_USA_Intersection_EP1.txt --split all
  run "DR_DEU_Merging_MT (location held out)" "$model" --data $m/DR_DEU_Merging_MT.txt --split all
  run "test split, 3 s (INTERACTION's horizon)" "$model" $train --split test --future 3
  run "Waymo scenes (held out), 5 cm jitter, 5 % heading flips" "$model" --data "$perturbed/manifest.txt" --split all
done
mkdir -p "$(dirname "$out")"
cp "$tmp" "$out.jsonl"
python3 scripts/onboard_report.py "$out.jsonl" > "$out.md"
cat "$out.md"
