#!/usr/bin/env python3
"""How a model's most confident hypothesis drifts away from a standing car.

For every sample whose true future moves under 1 m (filter_effect.py's "standing"), the distance
of the most confident hypothesis from the truth's first waypoint at steps 10, 20, 30, 40, 50:
the median and the share within 2 m at each, and the growth exponent p of the median between
steps 10 and 50 (distance ~ t^p): p near 2 is a constant acceleration (a decoder that integrates
accelerations from a small bias), near 1 a constant velocity, near 0 a fixed offset.
Prints one JSON line.

  parked_drift.py PRED.csv TRUTH.csv     (catf eval --pred-out / --truth-out)
"""
import json
import math
import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from filter_effect import first_hypotheses, motion, read_truth  # noqa: E402

STEPS = (10, 20, 30, 40, 50)


def main(pred_path, truth_path):
    truth, first = read_truth(truth_path), first_hypotheses(pred_path)
    distances = {s: [] for s in STEPS}
    for key, t in truth.items():
        if key not in first or motion(t) != "standing":
            continue
        h, origin = first[key], t[min(t)]
        if all(s in h for s in STEPS):
            for s in STEPS:
                distances[s].append(math.dist(h[s], origin))
    n = len(distances[STEPS[0]])
    if n == 0:
        sys.exit("parked_drift: no standing sample with all of steps " + ", ".join(map(str, STEPS)))
    median = {s: statistics.median(distances[s]) for s in STEPS}
    within = {s: sum(d <= 2.0 for d in distances[s]) / n for s in STEPS}
    first_m, last_m = median[STEPS[0]], median[STEPS[-1]]
    exponent = math.log(last_m / first_m) / math.log(STEPS[-1] / STEPS[0]) if first_m > 0 and last_m > 0 else None
    print(json.dumps({"standing_samples": n, "median_m": {str(s): round(median[s], 3) for s in STEPS},
                      "within_2m": {str(s): round(within[s], 3) for s in STEPS},
                      "growth_exponent": None if exponent is None else round(exponent, 2)}))


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
