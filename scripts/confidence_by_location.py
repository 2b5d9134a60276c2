#!/usr/bin/env python3
"""The most confident output's calibration per location, from `catf eval --pred-out P
--truth-out T` (docs/experiments/confidence_by_location.md): for each location (the scene id's
first part) its samples, mean confidence, the rate at which that output has the lowest ADE of
the K, and the ECE of `catf eval` (10 equal bins); then the same confidences recalibrated on
all the other locations (a logistic fit on their logit), to see whether a calibration carries
over to a location it has not seen.
  python3 scripts/confidence_by_location.py PRED.csv TRUTH.csv [PRED.csv TRUTH.csv ...]"""
import collections
import csv
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from filter_effect import read_truth  # noqa: E402


def samples(pred_path, truth_path):
    """[((scene, agent), location, first output's confidence, 1 if it is the closest of the K else 0)]"""
    truth = read_truth(truth_path)
    err, conf = collections.defaultdict(lambda: collections.defaultdict(float)), {}
    for r in csv.DictReader(open(pred_path)):
        key, mode = (r["scene_id"], r["agent_id"]), int(r["mode"])
        steps = truth[key]
        xy = steps.get(int(r["step"]))
        if xy is not None:
            err[key][mode] += math.dist((float(r["x"]), float(r["y"])), xy) / len(steps)
        if mode == 0:
            conf[key] = float(r["confidence"])
    out = []
    for key, by_mode in err.items():
        best = min(by_mode, key=by_mode.get)
        out.append((key, key[0].split("/")[0], conf[key], 1.0 if best == 0 else 0.0))
    return out


def ece(p, y):
    bins = np.minimum((p * 10).astype(int), 9)
    return sum((bins == b).mean() * abs(p[bins == b].mean() - y[bins == b].mean()) for b in range(10) if (bins == b).any())


def platt(x, y, steps=30):
    """Weights of a logistic fit of y on (1, x), by Newton's method."""
    X = np.stack([np.ones_like(x), x], 1)
    w = np.zeros(2)
    for _ in range(steps):
        p = 1 / (1 + np.exp(-X @ w))
        w -= np.linalg.solve((X * (p * (1 - p))[:, None]).T @ X + 1e-6 * np.eye(2), X.T @ (p - y))
    return w


def main():
    rows = [s for i in range(1, len(sys.argv), 2) for s in samples(sys.argv[i], sys.argv[i + 1])]
    loc = np.array([r[1] for r in rows])
    p = np.array([r[2] for r in rows])
    y = np.array([r[3] for r in rows])
    logit = np.log(np.clip(p, 1e-4, 1 - 1e-4) / (1 - np.clip(p, 1e-4, 1 - 1e-4)))
    print("| location | samples | mean confidence | closest | ECE | recalibrated on the others: mean, ECE |")
    print("|---|---|---|---|---|---|")
    for name in sorted(set(loc)):
        m = loc == name
        w = platt(logit[~m], y[~m])
        q = 1 / (1 + np.exp(-(w[0] + w[1] * logit[m])))
        print(f"| {name} | {m.sum()} | {p[m].mean():.3f} | {y[m].mean():.3f} | {ece(p[m], y[m]):.3f} | {q.mean():.3f}, {ece(q, y[m]):.3f} |")
    print(f"| all | {len(y)} | {p.mean():.3f} | {y.mean():.3f} | {ece(p, y):.3f} | |")


if __name__ == "__main__":
    main()
