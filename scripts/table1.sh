#!/usr/bin/env bash
# The paper's Table 1 on our data, every row with several seeds, in pieces: each (data set, row,
# seed) is one run (train, then evaluate on every test sample with and without the filter, and on
# real data each test location alone too) whose result is a JSON file in $RUNS (docs/table1_runs,
# kept in the repository so that later sessions go on from it). A run already there is not
# repeated, so the script can be stopped and started again, and two copies may share $WORK and
# $RUNS (each run is claimed by a lock).
# Runs JOBS at a time, one libtorch thread each, and starts none after BUDGET_MINUTES. At the
# end (and with --report alone) scripts/table1_report.py merges every result so far into
# $OUT/results.md and $OUT/results.json (docs/table1_findings.md, written by hand, appended).
#
# Data sets: "town" (the synthetic town, seed 1: its train split, tested on its test split) and
# "interaction" (trained on the training recordings of five INTERACTION locations and NGSIM
# US-101, tested on every sample of two whole locations it never saw: DR_USA_Intersection_EP1
# and DR_DEU_Merging_MT).
#
#   bash scripts/table1.sh                      # everything: 2 data sets x 9 rows x 3 seeds
#   DATASETS=town ROWS="cv catf" SEEDS="1 2" BUDGET_MINUTES=60 bash scripts/table1.sh
#   bash scripts/table1.sh --report             # merge what is there
#   bash scripts/table1.sh --locations          # evaluate older real runs location by location, then merge
# Settings (environment): DATASETS, ROWS, SEEDS, JOBS (2), BUDGET_MINUTES (110), TOWN_MINUTES
# (10) and REAL_MINUTES (50) per training, WORK (build/table1: models, locks, the feature
# cache), RUNS (docs/table1_runs), OUT (docs), CATF
# (build/bin/catf), TRAIN_EXTRA and EVAL_EXTRA (more flags, e.g. for a smoke test).
set -euo pipefail
cd "$(dirname "$0")/.."
catf=${CATF:-build/bin/catf}
work=${WORK:-build/table1}
runs=${RUNS:-docs/table1_runs}
out=${OUT:-docs}
export OMP_WAIT_POLICY=PASSIVE OPENBLAS_NUM_THREADS=1 CATF_CACHE_DIR=${CATF_CACHE_DIR:-$work/cache}
manifests=data/manifests
train_manifests="DR_USA_Intersection_GL DR_USA_Intersection_MA DR_USA_Roundabout_EP DR_USA_Roundabout_FT DR_USA_Intersection_EP0 NGSIM_US101_train"
test_manifests="DR_USA_Intersection_EP1 DR_DEU_Merging_MT"

train_args() {  # the catf train flags of a row
  case $1 in
    mtp) echo "--kind mtp" ;;
    trajectron) echo "--kind trajectron" ;;
    resnet50) echo "--kind resnet50" ;;  # the cpu preset's backbone is resnet_tiny (the report says so)
    tf) echo "--kind tf --no-offroad-loss" ;;
    tf_offroad) echo "--kind tf --offroad-loss" ;;
    catf_no_offroad) echo "--kind catf --no-offroad-loss" ;;
    catf) echo "--kind catf --offroad-loss" ;;
    catf_l) echo "--kind catf_l --offroad-loss" ;;
    # Diagnostic: eq. 9's learned weights put L_o at 170-195x L_c on the town (catf model-info); this fixes 1000x.
    tf_offroad_w1000) echo "--kind tf --offroad-loss --set offroad_weight=1000" ;;
    # Diagnostic: CATF with the bundled model's raster recipe (beyond the map's extent unknown, not off-road; 30 % of
    # rasters cropped to a random small extent), against MT's map ending just past its recorded area.
    catf_unknown_outside) echo "--kind catf --offroad-loss --set unknown_outside_map=1 --set map_crop=0.3" ;;
    *) echo "table1: no row '$1'" >&2; return 1 ;;
  esac
}

data_args() {  # data set, train|test: the data flags
  local m flags=""
  case $1 in
    town) echo "" ;;
    interaction)
      if [ "$2" = train ]; then for m in $train_manifests; do flags+=" --data $manifests/$m.txt"; done
      else for m in $test_manifests; do flags+=" --data $manifests/$m.txt"; done; fi
      echo "$flags" ;;
    *) echo "table1: no data set '$1'" >&2; return 1 ;;
  esac
}

one() {  # one run: data set, row, seed
  local d=$1 row=$2 seed=$3 name="$1.$2.s$3"
  local result=$runs/$name.json
  [ -f "$result" ] && return 0
  if [ "$(date +%s)" -ge "$(cat "$work/deadline")" ]; then
    echo "table1: $name left for a later run (budget spent)" >&2
    return 0
  fi
  mkdir "$work/locks/$name" 2>/dev/null || return 0  # another copy has it
  # EXIT, not RETURN: a failed step ends this process (set -e), and its lock must not outlive it.
  # shellcheck disable=SC2064  # expanded now: $name is local
  trap "rmdir '$work/locks/$name' 2>/dev/null || true" EXIT
  local model=cv minutes split=test train_json="null" start=$SECONDS
  [ "$d" = town ] || split=all
  if [ "$row" != cv ]; then
    model=$work/models/$name.catf
    minutes=$TOWN_MINUTES
    [ "$d" = town ] || minutes=$REAL_MINUTES
    echo "table1: $name: training ($minutes min)" >&2
    # shellcheck disable=SC2046,SC2086
    $catf train $(data_args "$d" train) $(train_args "$row") --seed "$seed" --threads 1 --max-minutes "$minutes" \
      --epochs 100 --warmup-epochs 1 --val-limit 5000 --out "$model" --quiet --json $TRAIN_EXTRA \
      > "$work/models/$name.train.json"
    train_json=$(tail -n 1 "$work/models/$name.train.json")
  fi
  local evals="" filter line
  for filter in "" --filter; do
    # shellcheck disable=SC2046,SC2086
    line=$($catf eval $(data_args "$d" test) --model "$model" --split $split $filter --threads 1 --json $EVAL_EXTRA)
    evals+="${evals:+,}$line"
  done
  local by=""
  [ "$d" = town ] || by=$(by_location "$model")
  # The machine too: runs are time-capped, so a slower machine trains a row's seed on fewer samples.
  local machine
  machine="$(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores"
  printf '{"dataset":"%s","model":"%s","seed":%s,"machine":"%s","seconds":%s,"train":%s,"evals":[%s],"by_location":[%s]}\n' \
    "$d" "$row" "$seed" "$machine" $((SECONDS - start)) "$train_json" "$evals" "$by" > "$result.tmp"
  mv "$result.tmp" "$result"
  echo "table1: $name done in $((SECONDS - start)) s" >&2
}

by_location() {  # model: each test location alone, without and with the filter, as eval lines with "location"
  local m filter line out=""
  for m in $test_manifests; do
    for filter in "" --filter; do
      # shellcheck disable=SC2086
      line=$($catf eval --data "$manifests/$m.txt" --model "$1" --split all $filter --threads 1 --json $EVAL_EXTRA)
      out+="${out:+,}${line%\}},\"location\":\"$m\"}"
    done
  done
  echo "$out"
}

backfill_locations() {  # real runs written before by_location existed, whose model is still in $work
  local result name model by
  for result in "$runs"/interaction.*.json; do
    grep -q '"by_location"' "$result" && continue
    name=$(basename "$result" .json)
    model=$work/models/$name.catf
    case $name in interaction.cv.*) model=cv ;; esac
    [ "$model" = cv ] || [ -f "$model" ] || { echo "table1: $name: no model in $work/models, left as it is" >&2; continue; }
    by=$(by_location "$model")
    python3 -c 'import json, sys; r = json.load(open(sys.argv[1])); r["by_location"] = json.loads("[" + sys.argv[2] + "]")
print(json.dumps(r))' "$result" "$by" > "$result.tmp"
    mv "$result.tmp" "$result"
    echo "table1: $name: evaluated by location" >&2
  done
}

report() {
  python3 scripts/table1_report.py "$runs" "$out" "$manifests" "$train_manifests" "$test_manifests" \
    "${TOWN_MINUTES}" "${REAL_MINUTES}"
}

TOWN_MINUTES=${TOWN_MINUTES:-10}
REAL_MINUTES=${REAL_MINUTES:-50}
TRAIN_EXTRA=${TRAIN_EXTRA:-}
EVAL_EXTRA=${EVAL_EXTRA:-}

case ${1:-} in
  --one) shift; one "$@"; exit ;;
  --report) report; exit ;;
  --locations) backfill_locations; report; exit ;;
esac

mkdir -p "$runs" "$work/models" "$work/locks" "$CATF_CACHE_DIR"
echo $(( $(date +%s) + ${BUDGET_MINUTES:-110} * 60 )) > "$work/deadline"
seeds=${SEEDS:-1 2 3}
for d in ${DATASETS:-town interaction}; do
  for row in ${ROWS:-cv mtp trajectron resnet50 tf tf_offroad catf_no_offroad catf catf_l}; do
    for seed in $seeds; do
      [ "$row" = cv ] && [ "$seed" != "${seeds%% *}" ] && continue  # nothing random in cv
      echo "$d $row $seed"
    done
  done
done | xargs -P "${JOBS:-2}" -L 1 bash "$0" --one
report
