#!/usr/bin/env python3
"""What the feasibility filter demotes: for the samples whose most confident hypothesis it
changes, where the demoted hypothesis leaves the road, and how far each one travels.

Reads one map (any format catf reads) and one location's predictions without and with
`--filter` and its truth (`catf eval --pred-out/--truth-out`). For the changed samples it prints
one JSON line: how many; of the demoted hypotheses' off-road waypoints, the share beyond the map's
extent (where the map says nothing); the median first off-road step; the share of the truth's
waypoints that are off-road; and the median distance covered in the horizon by the truth, the
demoted and the promoted hypothesis, and how often the demoted one was the closer to the truth.
Needs the catf Python package (build/python on PYTHONPATH).

  filter_demoted.py MAP NOFILTER.csv FILTER.csv TRUTH.csv
"""
import math
import json
import os
import statistics
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import catf  # noqa: E402
from filter_effect import ade, first_hypotheses, read_truth  # noqa: E402


def travel(points):
    steps = sorted(points)
    return math.dist(points[steps[0]], points[steps[-1]])


def main(map_path, nofilter, filtered, truth_path):
    index = catf.GridIndex.build(catf.load_map(map_path))
    x0, y0, x1, y1 = index.extent
    truth, before, after = read_truth(truth_path), first_hypotheses(nofilter), first_hypotheses(filtered)
    changed = [k for k in truth if k in before and k in after and before[k] != after[k]]
    if not changed:
        sys.exit("filter_demoted: the filter changed no first hypothesis")
    beyond = offroad = truth_off = truth_all = 0
    first_off, closer = [], 0
    for key in changed:
        steps = sorted(before[key])
        pts = np.array([before[key][s] for s in steps])
        on = index.drivable(pts)
        off = np.flatnonzero(~on)
        offroad += len(off)
        if len(off):
            first_off.append(steps[off[0]])
            p = pts[off]
            beyond += int(np.sum((p[:, 0] < x0) | (p[:, 0] > x1) | (p[:, 1] < y0) | (p[:, 1] > y1)))
        t = np.array([truth[key][s] for s in sorted(truth[key])])
        truth_off += int(np.sum(~index.drivable(t)))
        truth_all += len(t)
        closer += ade(before[key], truth[key]) < ade(after[key], truth[key])
    print(json.dumps({
        "changed": len(changed),
        "demoted_offroad_waypoints": offroad,
        "demoted_offroad_beyond_extent": round(beyond / max(offroad, 1), 4),
        "demoted_first_offroad_step_median": statistics.median(first_off) if first_off else None,
        "truth_offroad_share": round(truth_off / max(truth_all, 1), 5),
        "travel_median_m": {"truth": round(statistics.median(travel(truth[k]) for k in changed), 2),
                            "demoted": round(statistics.median(travel(before[k]) for k in changed), 2),
                            "promoted": round(statistics.median(travel(after[k]) for k in changed), 2)},
        "demoted_was_closer": round(closer / len(changed), 4)}))


if __name__ == "__main__":
    if len(sys.argv) != 5:
        sys.exit(__doc__)
    main(*sys.argv[1:5])
