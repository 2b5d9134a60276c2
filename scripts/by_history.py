#!/usr/bin/env python3
"""minADE_1 by how much history each sample had, for predictions from `catf eval --gaps
--pred-out P --truth-out T` on an INTERACTION-format manifest: whole history, short (none, or only
the newest 1-3 or 4-9, of the 10 states before t observed) or with holes, each split moving / still
(0.5 m/s at t). Shows where perception's short tracks cost (docs/onboard_gaps.md).
  python3 scripts/by_history.py MANIFEST TRUTH.csv NAME=PRED.csv [NAME=PRED.csv ...]
The last NAME is the reference of the ratio column (constant velocity, say)."""
import collections
import csv
import gzip
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from filter_effect import ade, first_hypotheses, read_truth  # noqa: E402

HISTORY = 10  # states before t


def read_tracks(manifest):
    """{file stem: {track id: {frame: speed}}} for every tracks file of the manifest."""
    out = {}
    for line in open(manifest):
        line = line.split("#")[0].strip()
        if not line:
            continue
        path = os.path.join(os.path.dirname(manifest), line.split()[1])
        opener = gzip.open if path.endswith(".gz") else open
        frames = collections.defaultdict(dict)
        with opener(path, "rt") as f:
            for r in csv.DictReader(f):
                frames[r["track_id"]][int(r["frame_id"])] = math.hypot(float(r["vx"]), float(r["vy"]))
        stem = os.path.basename(path)
        out[stem[: stem.index(".csv")]] = frames
    return out


def history_kind(frames, t):
    seen = [(t - j) in frames for j in range(HISTORY, 0, -1)]
    if all(seen):
        return "whole"
    if True not in seen:
        return "none"
    first = seen.index(True)
    if not all(seen[first:]):
        return "holes"
    return "short 1-3" if HISTORY - first <= 3 else "short 4-9"


def main():
    manifest, truth_path, named = sys.argv[1], sys.argv[2], [a.split("=", 1) for a in sys.argv[3:]]
    tracks = read_tracks(manifest)
    truth = read_truth(truth_path)
    preds = {name: first_hypotheses(path) for name, path in named}
    sums = collections.defaultdict(lambda: collections.defaultdict(float))
    for key, steps in truth.items():
        stem, frame = key[0].split("/")[-1].split("@")
        frames = tracks[stem][key[1]]
        group = (history_kind(frames, int(frame)), "moving" if frames[int(frame)] >= 0.5 else "still")
        sums[group]["n"] += 1
        for name, p in preds.items():
            sums[group][name] += ade(p[key], steps)
    names = [n for n, _ in named]
    print("| history | at t | samples | " + " | ".join(f"{n} minADE_1" for n in names) + f" | {names[0]} / {names[-1]} |")
    print("|---" * (len(names) + 4) + "|")
    for group, s in sorted(sums.items()):
        n = s["n"]
        ratio = s[names[0]] / s[names[-1]] if s[names[-1]] > 0 else float("nan")
        print(f"| {group[0]} | {group[1]} | {int(n)} | " + " | ".join(f"{s[m] / n:.3f}" for m in names) + f" | {ratio:.3f} |")


if __name__ == "__main__":
    main()
