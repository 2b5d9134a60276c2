#!/usr/bin/env python3
"""INTERACTION recordings cut into the prediction benchmark's cases, to evaluate a model the
benchmark's way on recordings it never trained on (`catf eval --future 3` on the output):
consecutive 40-frame windows (4 s at 10 Hz) of every recording given, frames renumbered 1..40,
one case_id per window (the benchmark's layout: case_id first, then the recording's columns).
  python3 scripts/cut_cases.py OUT.csv TRACKS.csv[.gz] [TRACKS ...] [--every 40]
Windows start every --every frames (40: no overlap); one with nobody at its frame 10 (the
present) is left out. Writes plain CSV atomically."""
import argparse
import csv
import gzip
import os
from collections import defaultdict


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("tracks", nargs="+")
    ap.add_argument("--every", type=int, default=40)
    a = ap.parse_args()
    case = 0
    with open(a.out + ".tmp", "w", newline="") as out:
        writer = None
        for path in a.tracks:
            opener = gzip.open if path.endswith(".gz") else open
            with opener(path, "rt", newline="") as f:
                reader = csv.DictReader(f)
                by_frame = defaultdict(list)
                for row in reader:
                    by_frame[int(row["frame_id"])].append(row)
            if writer is None:
                writer = csv.DictWriter(out, fieldnames=["case_id"] + reader.fieldnames)
                writer.writeheader()
            first, last = min(by_frame), max(by_frame)
            for start in range(first, last - 39 + 1, a.every):
                if not by_frame.get(start + 9):
                    continue  # nobody at the present (frame 10): not a case
                case += 1
                for f in range(start, start + 40):
                    for row in by_frame.get(f, []):
                        row = dict(row, case_id=case, frame_id=f - start + 1)
                        if row.get("timestamp_ms"):
                            row["timestamp_ms"] = (f - start + 1) * 100
                        writer.writerow(row)
    os.replace(a.out + ".tmp", a.out)
    print(f"{a.out}: {case} cases")


if __name__ == "__main__":
    main()
