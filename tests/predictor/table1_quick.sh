#!/usr/bin/env bash
# scripts/table1.sh end to end on a tiny town (3 optimiser steps per run, 100 test samples), two
# seeds of two rows and cv: every run written, nothing repeated when started again, and a
# results.json in the issue's format with a mean and standard deviation per metric.
#   table1_quick.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1
source=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export WORK=$work RUNS=$work/runs OUT=$work/out CATF=$build/bin/catf DATASETS=town ROWS="cv mtp catf" SEEDS="1 2" JOBS=2 \
  TRAIN_EXTRA="--max-steps 3 --town-duration 120 --town-vehicles 30" \
  EVAL_EXTRA="--town-duration 120 --town-vehicles 30 --max-samples 100"
bash "$source/scripts/table1.sh" 2> "$work/log"
runs=$(ls "$work/runs" | wc -l)
[ "$runs" -eq 5 ] || { echo "expected 5 runs (cv once, 2 rows x 2 seeds), got $runs"; cat "$work/log"; exit 1; }
before=$(stat -c %Y "$work"/runs/*.json | sort | tr '\n' ' ')
bash "$source/scripts/table1.sh" 2>> "$work/log"
after=$(stat -c %Y "$work"/runs/*.json | sort | tr '\n' ' ')
[ "$before" = "$after" ] || { echo "a finished run was repeated"; exit 1; }
python3 - "$work/out/results.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
assert d["machine"] and [x["name"] for x in d["datasets"]] == ["town", "interaction"], d["datasets"]
rows = {(r["dataset"], r["model"], r["filter"]): r for r in d["rows"]}
assert set(rows) == {("town", m, f) for m in ("cv", "mtp", "catf") for f in (False, True)}, sorted(rows)
catf = rows[("town", "catf", False)]
assert catf["seeds"] == [1, 2] and catf["samples"] == 100 and catf["preset"] == "cpu", catf
for m in ("minADE_1", "minADE_3", "minADE_6", "minFDE_1", "minFDE_3", "minFDE_6", "offroad_rate_3", "nll"):
    assert set(catf[m]) == {"mean", "std"} and catf[m]["std"] >= 0, (m, catf[m])
assert rows[("town", "cv", False)]["seeds"] == [1] and rows[("town", "cv", False)]["minADE_1"]["std"] == 0
assert catf["epochs"] >= 1 and catf["samples_seen"] > 0, catf
assert len(catf["per_seed"]["offroad_rate_3"]) == 2, catf["per_seed"]
assert len(catf["machines"]) == 2 and all(m.endswith(" cores") for m in catf["machines"]), catf["machines"]
print("table1_quick: ok")
PY
grep -q "Rows without runs yet" "$work/out/results.md"
grep -q "^Every training ran on .*, [0-9]* cores\.$" "$work/out/results.md"  # one machine here
grep -q "The filter on CATF: .*paired over 2 seeds: \*\*" "$work/out/results.md"  # the filter judged on both seeds
# What is left, per data set: the town's line names the rows not run, not those done with both seeds.
town_todo=$(grep -m1 "^Still to run for seeds 1, 2 of every row: " "$work/out/results.md")
case $town_todo in *"Trajectron seeds 1, 2;"*) ;; *) echo "town's runs still to do not listed: $town_todo"; exit 1 ;; esac
case $town_todo in *MTP*|*"CATF seed"*|*"Constant velocity"*) echo "a finished row listed as still to run: $town_todo"; exit 1 ;; esac
# A run that fails (here: a flag catf does not know) leaves no lock behind, so a later start retries it.
if TRAIN_EXTRA="--no-such-flag" bash "$source/scripts/table1.sh" --one town tf 1 2>> "$work/log"; then
  echo "a run with a bad flag succeeded"; exit 1
fi
[ ! -e "$work/locks/town.tf.s1" ] || { echo "a failed run left its lock"; exit 1; }
# Real runs' by_location results make the report's location-by-location table (a town run relabelled
# as a real one stands in for a trained model here: no real data is needed).
python3 - "$work/runs" <<'PY'
import json, sys
r = json.load(open(sys.argv[1] + "/town.catf.s1.json"))
r["dataset"] = "interaction"
r["by_location"] = [dict(e, location=place, minADE_1=e["minADE_1"] + i, outside_map_rate_3=0.0)
                    for i, place in enumerate(["DR_USA_Intersection_EP1", "DR_DEU_Merging_MT"]) for e in r["evals"]]
json.dump(r, open(sys.argv[1] + "/interaction.catf.s1.json", "w"))
# A one-hypothesis row: its best epoch's validation has K = 1 metrics only.
r["model"] = "resnet50"
r["train"]["report"]["best"] = {k: v for k, v in r["train"]["report"]["best"].items() if not k.endswith(("_3", "_6"))}
json.dump(r, open(sys.argv[1] + "/interaction.resnet50.s1.json", "w"))
PY
bash "$source/scripts/table1.sh" --report 2>> "$work/log"
grep -q "^### Location by location" "$work/out/results.md" || { echo "no location-by-location table"; exit 1; }
grep -q "^| CATF | no | 1 | " "$work/out/results.md" || { echo "CATF missing from the location table"; exit 1; }
python3 - "$work/out/results.json" <<'PY'
import json, sys
rows = {(r["location"], r["filter"]): r for r in json.load(open(sys.argv[1]))["by_location"] if r["model"] == "catf"}
assert len(rows) == 4, sorted(rows)
ep1, mt = rows[("DR_USA_Intersection_EP1", False)], rows[("DR_DEU_Merging_MT", False)]
assert abs(mt["minADE_1"]["mean"] - ep1["minADE_1"]["mean"] - 1.0) < 1e-9, (ep1, mt)  # each location its own
cnn = [r for r in json.load(open(sys.argv[1]))["rows"] if r["model"] == "resnet50" and not r["filter"]]
assert len(cnn) == 1 and "val_minADE_1" in cnn[0] and "val_minADE_6" not in cnn[0], cnn
print("table1_quick: by location ok")
PY
