#!/usr/bin/env bash
# scripts/filter_effect.py on three crafted samples: a straight car whose first hypothesis the
# filter swaps for a worse one, a turning car it leaves alone, a standing car.
#   filter_effect_test.sh SOURCE_DIR
set -euo pipefail
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
{
  echo "scene_id,agent_id,step,x,y,avail"
  for s in 1 2 3; do echo "r@1,1,$s,$s,0,1"; done        # straight along x
  for s in 1 2 3; do echo "r@1,2,$s,0,$((s * s)),1"; done # along y, then ...
  echo "r@1,3,1,0,0,1"; echo "r@1,3,2,0,0,1"; echo "r@1,3,3,0,0.1,1"  # standing
} > "$dir/truth.csv"
# ... agent 2's last step turns: replace its last waypoint with one off to the side.
sed -i 's/^r@1,2,3,0,9,1$/r@1,2,3,5,4,1/' "$dir/truth.csv"
hyp() {  # agent, mode, confidence, then x,y per step
  local a=$1 m=$2 c=$3 s=1
  shift 3
  for p in "$@"; do echo "r@1,$a,$m,$c,$s,$p"; s=$((s + 1)); done
}
{
  echo "scene_id,agent_id,mode,confidence,step,x,y"
  hyp 1 0 0.7 1,0 2,0 3,0; hyp 1 1 0.3 1,1 2,2 3,3
  hyp 2 0 0.6 0,1 0,4 5,4; hyp 2 1 0.4 0,1 0,4 0,9
  hyp 3 0 0.9 0,0 0,0 0,0
} > "$dir/nofilter.csv"
{
  echo "scene_id,agent_id,mode,confidence,step,x,y"
  hyp 1 0 0.2 1,0 2,0 3,0; hyp 1 1 0.8 1,1 2,2 3,3
  hyp 2 0 0.6 0,1 0,4 5,4; hyp 2 1 0.4 0,1 0,4 0,9
  hyp 3 0 0.9 0,0 0,0 0,0
} > "$dir/filter.csv"
python3 "$1/scripts/filter_effect.py" "$dir/nofilter.csv" "$dir/filter.csv" "$dir/truth.csv" > "$dir/out"
python3 - "$dir/out" <<'PY'
import json, sys
rows = {r["class"]: r for r in map(json.loads, open(sys.argv[1]))}
assert set(rows) == {"all", "straight", "turning", "standing"}, rows
assert rows["straight"] == {"class": "straight", "samples": 1, "changed": 1, "better": 0, "worse": 1,
                            "minADE_1_change": 2.0}, rows["straight"]  # errors 0 -> (1 + 2 + 3) / 3
assert rows["turning"]["changed"] == 0 and rows["standing"]["changed"] == 0, rows
assert rows["all"]["samples"] == 3 and rows["all"]["worse"] == 1, rows["all"]
print("filter_effect: ok")
PY
