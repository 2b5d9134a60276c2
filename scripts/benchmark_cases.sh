#!/usr/bin/env bash
# The INTERACTION benchmark's protocol on the two locations never trained on: every recording
# of DR_USA_Intersection_EP1 and DR_DEU_Merging_MT cut into the benchmark's cases
# (scripts/cut_cases.py), then `catf eval --future 3 --split all` of each model and constant
# velocity; one JSON line per (location, model) in OUT (default docs/benchmark_cases.jsonl).
#   bash scripts/benchmark_cases.sh [OUT] [MODEL...]   # default model: catf_cpu
set -euo pipefail
cd "$(dirname "$0")/.."
catf=${CATF:-build/bin/catf}
out=${1:-docs/benchmark_cases.jsonl}
shift || true
models=("${@:-catf_cpu}")
export OMP_WAIT_POLICY=PASSIVE
source scripts/eval_line.sh
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
: > "$tmp/out.jsonl"
for location in DR_USA_Intersection_EP1 DR_DEU_Merging_MT; do
  manifest=data/manifests/$location.txt
  map=$(grep -v '^#' "$manifest" | head -1 | awk '{print $1}')
  # shellcheck disable=SC2046
  python3 scripts/cut_cases.py "$tmp/$location.csv" $(grep -v '^#' "$manifest" | awk -v d=data/manifests '{print d "/" $2}')
  echo "$(realpath "data/manifests/$map") $location.csv" > "$tmp/$location.txt"
  for model in "${models[@]}" cv; do
    eval_line "$tmp/out.jsonl" "$location cases" "$model" --threads 2 --data "$tmp/$location.txt" --split all --future 3
  done
done
mkdir -p "$(dirname "$out")"
cp "$tmp/out.jsonl" "$out"
