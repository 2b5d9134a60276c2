#!/usr/bin/env python3
"""The online recalibration of the first output's confidence (ModelConfig::confidence_adapt,
docs/experiments/online_confidence.md), replayed on `catf eval --pred-out P --truth-out T`
(run with --confidence-adapt 0), location by location: the ECE of the shipped confidences, of
the same after the online rule, and, for a location the calibration never saw, of a logistic
recalibration fitted on the other locations, without and with the online rule. The rule is
catf's: per recording, a sample's resolved outcomes are the samples whose whole future lies at
or before its t, stopped (history speed < 0.5 m/s) and moving apart; the logit moves by the
MAP shift under a Gaussian prior of strength PRIOR. Speeds come from the recordings'
INTERACTION-format tracks under DATA (scene ids LOCATION/RECORDING@FRAME; waymo/... for the
Waymo scenes); other samples (NGSIM) are left out.
  python3 scripts/confidence_online.py DATA PRED.csv TRUTH.csv [PRIOR ...]   # priors: 10"""
import collections
import csv
import gzip
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from confidence_by_location import ece, platt, samples  # noqa: E402

HISTORY, FUTURE, DT, STOPPED = 10, 50, 0.1, 0.5


def track_file(data, recording):
    location, name = recording.split("/", 1)
    if location == "waymo":
        return os.path.join(data, "waymo", name + ".csv.gz")
    return os.path.join(data, "interaction", "recorded_trackfiles", location, name + ".csv.gz")


def positions(path):
    """{(track_id, frame): (x, y)} of one recording."""
    opener = gzip.open if path.endswith(".gz") else open
    with opener(path, "rt") as f:
        return {(r["track_id"], int(r["frame_id"])): (float(r["x"]), float(r["y"])) for r in csv.DictReader(f)}


def history_speed(at, agent, frame):
    """catf's history_speed: from the oldest observed state of the last second to t."""
    now = at.get((agent, frame))
    for back in range(HISTORY, 0, -1):
        old = at.get((agent, frame - back))
        if old is not None and now is not None:
            return math.dist(old, now) / (back * DT)
    return 0.0


def shift(z, y, prior, b=0.0):
    for _ in range(20):
        q = 1 / (1 + np.exp(-(z + b)))
        step = ((y - q).sum() - prior * b) / ((q * (1 - q)).sum() + prior)
        b += step
        if abs(step) < 1e-6:
            break
    return b


def online(z, y, rec, frame, moving, prior):
    out = z.copy()
    for r in set(rec):
        idx = np.where(rec == r)[0]
        idx = idx[np.argsort(frame[idx], kind="stable")]
        for i in idx:
            seen = idx[(frame[idx] + FUTURE <= frame[i]) & (moving[idx] == moving[i])]
            if len(seen):
                out[i] = z[i] + shift(z[seen], y[seen], prior)
    return out


def main():
    data, pred, truth = sys.argv[1:4]
    priors = [float(a) for a in sys.argv[4:]] or [10.0]
    rows, cache = [], {}
    for key, loc, conf, hit in sorted(samples(pred, truth)):
        recording, frame = key[0].split("@")
        path = track_file(data, recording)
        if not os.path.exists(path):
            continue
        if path not in cache:
            cache = {path: positions(path)}
        speed = history_speed(cache[path], key[1], int(frame))
        rows.append((loc, recording, int(frame), conf, hit, speed >= STOPPED))
    loc, rec = np.array([r[0] for r in rows]), np.array([r[1] for r in rows])
    frame, y, moving = np.array([r[2] for r in rows]), np.array([r[4] for r in rows]), np.array([r[5] for r in rows])
    p = np.clip(np.array([r[3] for r in rows]), 1e-4, 1 - 1e-4)
    z = np.log(p / (1 - p))
    names = sorted(set(loc))
    others = np.zeros_like(z)  # each location recalibrated on the others
    for name in names:
        w = platt(z[loc != name], y[loc != name])
        others[loc == name] = w[0] + w[1] * z[loc == name]
    columns = [("shipped", z), ("recalibrated on the others", others)]
    for prior in priors:
        columns += [(f"shipped, online {prior:g}", online(z, y, rec, frame, moving, prior)),
                    (f"on the others, online {prior:g}", online(others, y, rec, frame, moving, prior))]
    print("| location | samples | first is closest | " + " | ".join(c for c, _ in columns) + " |")
    print("|---|---|---|" + "---|" * len(columns))
    for name in names + ["all"]:
        m = loc == name if name != "all" else np.ones_like(y, dtype=bool)
        cells = [f"{ece(1 / (1 + np.exp(-c[m])), y[m]):.3f}" for _, c in columns]
        print(f"| {name} | {m.sum()} | {y[m].mean():.3f} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
