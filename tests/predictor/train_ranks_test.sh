#!/usr/bin/env bash
# catf train as two ranks on 127.0.0.1 (a tiny town, 3 steps): each rank prints its own --json
# line (rank 0 and 1, the same steps, each with its own all-reduce time), only rank 0 writes.
#   train_ranks_test.sh BUILD_DIR
set -euo pipefail
catf=$1/bin/catf
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
export OMP_WAIT_POLICY=PASSIVE OPENBLAS_NUM_THREADS=1
port=$((30500 + RANDOM % 1000))
flags="train --town-duration 120 --town-vehicles 30 --batch 8 --max-steps 3 --epochs 1000 --val-limit 1 --threads 1
  --world-size 2 --master 127.0.0.1:$port --dist-timeout 60 --quiet --json --out $tmp/model.catf"
# shellcheck disable=SC2086
"$catf" $flags --rank 1 > "$tmp/rank1.json" &
# shellcheck disable=SC2086
"$catf" $flags --rank 0 > "$tmp/rank0.json"
wait
python3 - "$tmp/rank0.json" "$tmp/rank1.json" <<'PY'
import json, sys
lines = [json.loads(open(f).read()) for f in sys.argv[1:]]
assert [l["rank"] for l in lines] == [0, 1], lines
assert all(l["report"]["steps"] == 3 for l in lines), [l["report"]["steps"] for l in lines]
assert all(l["report"]["allreduce_seconds"] > 0 for l in lines), [l["report"]["allreduce_seconds"] for l in lines]
print("train_ranks: ok")
PY
[ -f "$tmp/model.catf" ] || { echo "rank 0 wrote no model"; exit 1; }
