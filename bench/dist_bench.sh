#!/usr/bin/env bash
# Distributed training throughput: the cpu-preset CATF (batch 64) trained for STEPS optimiser
# steps on the synthetic town by one rank of one thread (the reference), one process of two
# threads (two data-parallel copies) and two ranks of one thread each (c10d/Gloo over
# 127.0.0.1), with the same global batch and with a global batch of 128, two independent
# one-thread trainings of batch 32 at once (the machine's ceiling), and two ranks again with the
# gradients sent in buckets of 0.25 MiB during the backward pass (--bucket-mb 0.25; the default
# sends them in one all-reduce after it), in the same run. One
# JSON line per configuration (train_samples_per_s: samples of the steps over the run's training
# seconds, validation excluded), then the comparison with the target of 1.7x the reference.
#   bash bench/dist_bench.sh [STEPS]      # default 300; CATF=path/to/catf
set -euo pipefail
cd "$(dirname "$0")/.."
catf=${CATF:-build/bin/catf}
steps=${1:-300}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
export OMP_WAIT_POLICY=PASSIVE OPENBLAS_NUM_THREADS=1
common="train --epochs 1000 --max-steps $steps --val-limit 1 --quiet --json"
rate() {  # rate NAME FILE [RANK1_FILE]: rank 0's training samples (every rank's) over its training seconds
  python3 - "$@" <<'PY'
import json, sys
reps = [json.load(open(f))["report"] for f in sys.argv[2:]]
r = reps[0]
line = {"config": sys.argv[1], "steps": r["steps"], "batch": r["train_samples"] // max(r["steps"], 1), "train_seconds": round(r["train_seconds"], 3),
        "train_samples_per_s": round(r["train_samples"] / r["train_seconds"], 1),
        "allreduce_share": round(r["allreduce_seconds"] / r["train_seconds"], 4)}
if len(reps) > 1:  # both ranks' waits: equal when the collective itself costs, unequal when one rank is slower
    line["allreduce_ms_per_step"] = [round(1e3 * x["allreduce_seconds"] / max(x["steps"], 1), 2) for x in reps]
    line["step_ms"] = round(1e3 * r["train_seconds"] / max(r["steps"], 1), 2)
    line["allreduce_buckets"] = r["allreduce_buckets"]
    line["allreduce_overlapped"] = round(r["allreduce_overlapped"], 3)
print(json.dumps(line))
PY
}
"$catf" $common --batch 64 --threads 1 --out "$tmp/one.catf" > "$tmp/one.json"
rate "1 rank x 1 thread" "$tmp/one.json" | tee "$tmp/lines"
"$catf" $common --batch 64 --threads 2 --out "$tmp/two_threads.catf" > "$tmp/two_threads.json"
rate "1 process x 2 threads" "$tmp/two_threads.json" | tee -a "$tmp/lines"
two_ranks() {  # NAME, then extra flags: two ranks of one thread each on 127.0.0.1
  local name=$1 port=$((29500 + RANDOM % 1000))
  shift
  "$catf" $common "$@" --threads 1 --world-size 2 --rank 1 --master 127.0.0.1:$port --out "$tmp/ranks.catf" > "$tmp/rank1.json" &
  "$catf" $common "$@" --threads 1 --world-size 2 --rank 0 --master 127.0.0.1:$port --out "$tmp/ranks.catf" > "$tmp/ranks.json"
  wait
  rate "$name" "$tmp/ranks.json" "$tmp/rank1.json" | tee -a "$tmp/lines"
}
two_ranks "2 ranks x 1 thread" --batch 64
# The same per-rank batch as the reference's (a global batch of 128): how data parallelism is
# usually scaled out, each rank keeping its batch.
two_ranks "2 ranks x 1 thread, batch 128" --batch 128
# The machine's ceiling for any data parallelism: two independent one-thread trainings at once,
# no communication, each with a rank's share of the batch (32); their samples/s summed.
independent() {  # NAME BATCH
  "$catf" $common --batch "$2" --threads 1 --seed 2 --out "$tmp/ind_b.catf" > "$tmp/ind_b.json" &
  "$catf" $common --batch "$2" --threads 1 --out "$tmp/ind_a.catf" > "$tmp/ind_a.json"
  wait
  python3 - "$1" "$tmp/ind_a.json" "$tmp/ind_b.json" <<'PY' | tee -a "$tmp/lines"
import json, sys
reps = [json.load(open(f))["report"] for f in sys.argv[2:]]
print(json.dumps({"config": sys.argv[1], "steps": reps[0]["steps"], "batch": reps[0]["train_samples"] // max(reps[0]["steps"], 1),
                  "train_samples_per_s": round(sum(r["train_samples"] / r["train_seconds"] for r in reps), 1)}))
PY
}
independent "2 independent processes x 1 thread, batch 32 each" 32
# Overlapped: buckets of gradients all-reduced while the backward pass goes on.
two_ranks "2 ranks x 1 thread, buckets of 0.25 MiB during the backward pass" --batch 64 --bucket-mb 0.25
python3 - "$tmp/lines" <<'PY'
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
ref, threads, ranks, ranks_128, ceiling, overlapped = (r["train_samples_per_s"] for r in rows)
print(json.dumps({"ranks_speedup": round(ranks / ref, 3), "ranks_speedup_batch_128": round(ranks_128 / ref, 3),
                  "ranks_speedup_overlapped": round(overlapped / ref, 3),
                  "threads_speedup": round(threads / ref, 3), "independent_speedup": round(ceiling / ref, 3),
                  "ranks_of_ceiling": round(ranks / ceiling, 3), "target_speedup": 1.7, "meets_target": ranks / ref >= 1.7}))
PY
