#!/usr/bin/env bash
# scripts/parked_drift.py on crafted samples: standing cars whose first hypothesis drifts at a
# constant acceleration give a growth exponent of 2 and at a constant speed 1; a moving car and a
# less confident hypothesis are ignored.
#   parked_drift_test.sh SOURCE_DIR
set -euo pipefail
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
python3 - "$dir" <<'PY'
import sys
d = sys.argv[1]
with open(f"{d}/truth.csv", "w") as t:
    t.write("scene_id,agent_id,step,x,y,avail\n")
    for agent, moving in ((1, False), (2, False), (3, True)):
        for s in range(1, 51):
            t.write(f"r@1,{agent},{s},{s if moving else 0},0,1\n")
def hyp(name, accel):
    with open(f"{d}/{name}.csv", "w") as p:
        p.write("scene_id,agent_id,mode,confidence,step,x,y\n")
        for agent in (1, 2, 3):
            for s in range(1, 51):
                x = 0.002 * s * s if accel else 0.1 * s
                p.write(f"r@1,{agent},0,0.8,{s},{x},0\n")
                p.write(f"r@1,{agent},1,0.2,{s},0,{-9 * s}\n")  # not the first: ignored
hyp("accel", True)
hyp("speed", False)
PY
python3 "$1/scripts/parked_drift.py" "$dir/accel.csv" "$dir/truth.csv" > "$dir/accel.json"
python3 "$1/scripts/parked_drift.py" "$dir/speed.csv" "$dir/truth.csv" > "$dir/speed.json"
python3 - "$dir" <<'PY'
import json, sys
a, v = (json.load(open(f"{sys.argv[1]}/{n}.json")) for n in ("accel", "speed"))
assert a["standing_samples"] == 2 and v["standing_samples"] == 2, (a, v)
assert abs(a["growth_exponent"] - 2.0) < 0.01 and abs(v["growth_exponent"] - 1.0) < 0.01, (a, v)
assert abs(a["median_m"]["50"] - 5.0) < 1e-6 and a["within_2m"]["30"] == 1.0 and a["within_2m"]["50"] == 0.0, a
print("parked_drift: ok")
PY
