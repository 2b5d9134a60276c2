#!/usr/bin/env bash
# Onboard perception's gappy tracks: the default model against constant velocity on the Waymo
# scenes never calibrated on, with `catf eval --gaps` (samples whose history or future misses
# frames count too), first as recorded, then with 5 cm of jitter, 5 % heading flips and 5 % or
# 20 % of the rows dropped (scripts/perturb_tracks.py, seeded). One JSON line per (data set,
# model) in OUT.jsonl, the tables of scripts/onboard_report.py in OUT.md.
#   bash scripts/onboard_gaps.sh [OUT] [MODEL...]   # defaults: docs/onboard_gaps, the bundled model
set -euo pipefail
cd "$(dirname "$0")/.."
catf=${CATF:-build/bin/catf}
out=${1:-docs/onboard_gaps}
shift || true
models=("${@:-catf_cpu}")
export OMP_WAIT_POLICY=PASSIVE
m=data/manifests
tmp=$(mktemp)
perturbed=$(mktemp -d)
trap 'rm -f "$tmp"; rm -rf "$perturbed"' EXIT
source scripts/eval_line.sh
sets=("recorded")
for drop in 0.05 0.2; do
  mkdir -p "$perturbed/$drop"
  grep -v '^#' $m/waymo_heldout.txt | while read -r map tracks; do
    name=$(basename "$tracks" .csv.gz)
    python3 scripts/perturb_tracks.py "$m/$tracks" "$perturbed/$drop/$name.csv" --drop "$drop"
    echo "$(realpath "$m/$map") $name.csv"
  done > "$perturbed/$drop/manifest.txt"
done
for model in "${models[@]}" cv; do
  eval_line "$tmp" "Waymo scenes (held out), gaps as recorded" "$model" --threads 2 \
    --data $m/waymo_heldout.txt --split all --gaps
  for drop in 0.05 0.2; do
    eval_line "$tmp" "Waymo scenes (held out), gaps, 5 cm jitter, 5 % flips, $drop of the rows dropped" "$model" \
      --threads 2 --data "$perturbed/$drop/manifest.txt" --split all --gaps --no-cache
  done
done
mkdir -p "$(dirname "$out")"
cp "$tmp" "$out.jsonl"
python3 scripts/onboard_report.py "$out.jsonl" > "$out.md"
cat "$out.md"
