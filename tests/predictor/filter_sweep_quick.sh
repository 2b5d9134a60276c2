#!/usr/bin/env bash
# scripts/filter_sweep.py on 60 samples of the shared EP1 recordings with the bundled model: its
# unfiltered row equals `catf eval`, its lambda=10 row `catf eval --filter --collision-weight 0`
# (catf filter has no tracks there, so no obstacles; so predicting once,
# then `catf filter` and `catf metrics`, scores as eval does), and filter_effect's lines are there
# (skips, exit 77, without the shared data).
#   filter_sweep_quick.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1
source=$2
cd "$source"
manifest=data/manifests/DR_USA_Intersection_EP1.txt
[ -f ../shared/data/interaction/maps/DR_USA_Intersection_EP1.osm ] || { echo "no shared data: skipped"; exit 77; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
model=data/models/catf_cpu.catf
eval_json() { "$build/bin/catf" eval --data $manifest --model $model --split all --max-samples 60 --threads 1 --json "$@" 2>/dev/null | tail -1; }
eval_json > "$out/plain.json"
eval_json --filter --collision-weight 0 > "$out/filter.json"  # catf filter without --tracks: no obstacles
python3 scripts/filter_sweep.py $model "$out/sweep.jsonl" $manifest --catf "$build/bin/catf" --max-samples 60 \
  --lambdas 1,10 2> "$out/log" > /dev/null || { cat "$out/log"; exit 1; }
python3 - "$out" <<'PY'
import json, sys
d = sys.argv[1]
plain, filtered = (json.load(open(f"{d}/{n}.json")) for n in ("plain", "filter"))
lines = [json.loads(l) for l in open(f"{d}/sweep.jsonl")]
rows = {l["setting"]: l for l in lines if "filter_effect" not in l}
assert set(rows) == {"none", "lambda=1", "lambda=10", "hard"}, rows.keys()
for setting, ref in (("none", plain), ("lambda=10", filtered)):
    row = rows[setting]
    assert row["samples"] == ref["samples"] == 60, (row, ref)
    for key in ("minADE_1", "minADE_6", "minFDE_1", "offroad_rate_1", "offroad_rate_3"):
        assert abs(row[key] - ref[key]) < 1e-4, (setting, key, row[key], ref[key])
effect = {l["filter_effect"]["class"]: l["filter_effect"] for l in lines if "filter_effect" in l}
assert "all" in effect and effect["all"]["samples"] == 60, effect
print("filter_sweep: the sweep scores as catf eval does;", rows["none"]["offroad_rate_3"], "->",
      rows["lambda=10"]["offroad_rate_3"])
PY
