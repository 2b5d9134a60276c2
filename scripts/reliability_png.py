#!/usr/bin/env python3
"""Reliability diagrams of the most confident hypothesis's confidence, from `catf eval --json`
lines (their `confidence_reliability` bins): per data set, each model's bins as points (mean
confidence against the share whose top hypothesis was the closest, the area the bin's samples)
with the diagonal, and its ECE in the legend. docs/experiments/online_confidence.md.
  python3 scripts/reliability_png.py ROWS.jsonl OUT.png --models M1,M2 --sets S1,S2,...
(MODEL: a row's model_name; SET: its dataset.) Written atomically."""
import argparse
import json
import os
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("rows")
    ap.add_argument("out")
    ap.add_argument("--models", required=True)
    ap.add_argument("--sets", required=True)
    a = ap.parse_args()
    models, sets = a.models.split(","), a.sets.split(",")
    rows = {(r["dataset"], r["model_name"]): r for r in map(json.loads, open(a.rows))}
    fig, axes = plt.subplots(1, len(sets), figsize=(4 * len(sets), 4.2), squeeze=False)
    for ax, name in zip(axes[0], sets):
        ax.plot([0, 1], [0, 1], color="0.6", lw=1)
        for model, colour in zip(models, ["tab:blue", "tab:orange", "tab:green"]):
            r = rows.get((name, model))
            if r is None:
                raise SystemExit(f"{a.rows}: no row for data set '{name}' and model '{model}'")
            bins = [b for b in r["confidence_reliability"] if b["samples"] > 0]
            total = sum(b["samples"] for b in bins)
            ax.scatter([b["confidence"] for b in bins], [b["closest"] for b in bins],
                       s=[12 + 600 * b["samples"] / total for b in bins], color=colour, alpha=0.6,
                       label=f"{model}: ECE {r['confidence_ece']:.3f}")
        ax.set_title(name, fontsize=9)
        ax.set_xlim(0, 1), ax.set_ylim(0, 1)
        ax.set_xlabel("top hypothesis's confidence (bin mean)")
        ax.set_ylabel("share whose top hypothesis was the closest")
        ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    fd, tmp = tempfile.mkstemp(suffix=".png", dir=os.path.dirname(os.path.abspath(a.out)))
    os.close(fd)
    fig.savefig(tmp, dpi=90)
    os.chmod(tmp, 0o644)  # mkstemp's 0600 is for the temporary file, not the image
    os.replace(tmp, a.out)


if __name__ == "__main__":
    main()
