#!/usr/bin/env python3
"""Where the feasibility filter changes the first hypothesis, and whether that helps.

Reads one model's predictions without and with `--filter` (`catf eval --pred-out`, the long CSV
`scene_id,agent_id,mode,confidence,step,x,y`) and the truth (`--truth-out`,
`scene_id,agent_id,step,x,y,avail`). For every sample whose most confident hypothesis the filter
changes, it compares the displacement error (ADE over the available steps) of the first
hypothesis before and after, split by what the car truly did: going straight or turning (its
heading at the end differs from the start by more than 30 degrees), standing (moving under 1 m).
Prints one JSON line per class and one for all.

  filter_effect.py NOFILTER.csv FILTER.csv TRUTH.csv
"""
import csv
import json
import math
import sys
from collections import defaultdict


def read_truth(path):
    truth = defaultdict(dict)
    for row in csv.DictReader(open(path)):
        if row.get("avail", "1") == "1":
            truth[(row["scene_id"], row["agent_id"])][int(row["step"])] = (float(row["x"]), float(row["y"]))
    return truth


def first_hypotheses(path):
    """Per sample, the waypoints of its most confident hypothesis (file order breaks ties)."""
    best, points = {}, defaultdict(dict)
    for row in csv.DictReader(open(path)):
        key = (row["scene_id"], row["agent_id"])
        confidence, mode = float(row["confidence"]), row["mode"]
        if key not in best or confidence > best[key][0]:
            best[key] = (confidence, mode)
        points[(key, mode)][int(row["step"])] = (float(row["x"]), float(row["y"]))
    return {key: points[(key, mode)] for key, (_, mode) in best.items()}


def ade(hypothesis, truth):
    steps = [s for s in truth if s in hypothesis]
    return sum(math.dist(hypothesis[s], truth[s]) for s in steps) / len(steps) if steps else float("nan")


def motion(truth):
    steps = sorted(truth)
    if len(steps) < 3 or math.dist(truth[steps[0]], truth[steps[-1]]) < 1.0:
        return "standing"
    def heading(a, b):
        return math.atan2(truth[b][1] - truth[a][1], truth[b][0] - truth[a][0])
    turn = heading(steps[-2], steps[-1]) - heading(steps[0], steps[1])
    turn = abs((turn + math.pi) % (2 * math.pi) - math.pi)
    return "turning" if turn > math.radians(30) else "straight"


def main(nofilter, filtered, truth_path):
    truth = read_truth(truth_path)
    before, after = first_hypotheses(nofilter), first_hypotheses(filtered)
    classes = defaultdict(lambda: {"samples": 0, "changed": 0, "better": 0, "worse": 0, "ade_change_sum": 0.0})
    for key, t in truth.items():
        if key not in before or key not in after:
            continue
        for name in (motion(t), "all"):
            c = classes[name]
            c["samples"] += 1
            a, b = ade(before[key], t), ade(after[key], t)
            if before[key] != after[key]:
                c["changed"] += 1
                c["better"] += b < a
                c["worse"] += b > a
            c["ade_change_sum"] += b - a
    for name, c in sorted(classes.items()):
        print(json.dumps({"class": name, "samples": c["samples"], "changed": c["changed"], "better": c["better"],
                          "worse": c["worse"], "minADE_1_change": round(c["ade_change_sum"] / max(c["samples"], 1), 4)}))


if __name__ == "__main__":
    main(*sys.argv[1:4])
