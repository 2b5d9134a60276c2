#!/usr/bin/env python3
"""Onboard perception's faults on an INTERACTION-format tracks file, to measure a model on them:
Gaussian position jitter (--jitter metres, per axis), heading flips by pi (--flips, a share of
the rows, velocity kept as the tracker gave it) and dropped frames (--drop, a share of the rows).
  python3 scripts/perturb_tracks.py IN.csv[.gz] OUT.csv [--jitter 0.05] [--flips 0.05] [--drop 0.05] [--seed 1]
Seeded, so a run repeats; writes plain CSV with the input's columns."""
import argparse
import csv
import gzip
import math
import random


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("src")
    ap.add_argument("dst")
    ap.add_argument("--jitter", type=float, default=0.05)
    ap.add_argument("--flips", type=float, default=0.05)
    ap.add_argument("--drop", type=float, default=0.05)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    rng = random.Random(a.seed)
    opener = gzip.open if a.src.endswith(".gz") else open
    with opener(a.src, "rt", newline="") as f, open(a.dst + ".tmp", "w", newline="") as out:
        reader = csv.DictReader(f)
        writer = csv.DictWriter(out, fieldnames=reader.fieldnames)
        writer.writeheader()
        for row in reader:
            if rng.random() < a.drop:
                continue
            row["x"] = f"{float(row['x']) + rng.gauss(0.0, a.jitter):.4f}"
            row["y"] = f"{float(row['y']) + rng.gauss(0.0, a.jitter):.4f}"
            if row.get("psi_rad") and rng.random() < a.flips:
                psi = float(row["psi_rad"]) + math.pi
                row["psi_rad"] = f"{math.atan2(math.sin(psi), math.cos(psi)):.5f}"
            writer.writerow(row)
    import os
    os.replace(a.dst + ".tmp", a.dst)


if __name__ == "__main__":
    main()
