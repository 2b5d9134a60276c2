#!/usr/bin/env bash
# Generalisation: a model and the constant-velocity baseline on every sample (1 s history, 5 s
# future, a sample every 10 frames) of locations the model never trained on, and on the
# synthetic town's test split; one JSON line per (model, data set) in OUT.jsonl, then the
# markdown tables of scripts/generalisation_report.py in OUT.md.
#   bash scripts/generalisation.sh [MODEL] [OUT]     # defaults: the bundled model, docs/generalisation
# HELDOUT: the held-out locations (default: DR_DEU_Merging_MT DR_USA_Intersection_EP1).
set -euo pipefail
cd "$(dirname "$0")/.."
catf=${CATF:-build/bin/catf}
model=${1:-catf_cpu}
out=${2:-docs/generalisation}
heldout=${HELDOUT:-DR_DEU_Merging_MT DR_USA_Intersection_EP1}
export OMP_WAIT_POLICY=PASSIVE
tmp=$(mktemp)
trap 'rm -f "$tmp"' EXIT
source scripts/eval_line.sh
run() { eval_line "$tmp" "$@"; }  # run NAME MODEL ARGS...
for location in $heldout; do
  manifest=data/manifests/$location.txt
  [ -f "$manifest" ] || { echo "generalisation: no $manifest" >&2; exit 1; }
  for m in "$model" cv; do run "$location" "$m" --data "$manifest" --split all; done
done
for m in "$model" cv; do run town "$m" --split test; done
mkdir -p "$(dirname "$out")"
cp "$tmp" "$out.jsonl"
python3 scripts/generalisation_report.py "$out.jsonl" "$model" > "$out.md"
cat "$out.md"
