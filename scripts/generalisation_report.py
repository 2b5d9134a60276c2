#!/usr/bin/env python3
"""Markdown tables from scripts/generalisation.sh's JSON lines: per data set the model beside
constant velocity, their ratios, and the targets of "The predictor learns real traffic"."""
import json
import sys


def main():
    path, model = sys.argv[1], sys.argv[2]
    rows = [json.loads(line) for line in open(path) if line.strip()]
    by = {(r["dataset"], r["model_name"]): r for r in rows}
    datasets = []
    for r in rows:
        if r["dataset"] not in datasets:
            datasets.append(r["dataset"])
    keys = ["minADE_1", "minADE_3", "minADE_6", "minFDE_1", "minFDE_3", "minFDE_6", "offroad_rate_3", "nll"]
    print("| data | samples | model | " + " | ".join(keys) + " | parked stay |")
    print("|---|---|---|" + "---|" * len(keys) + "---|")
    for d in datasets:
        for m in (model, "cv"):
            r = by.get((d, m))
            if not r:
                continue
            cells = [f"{r[k]:.3f}" if k != "offroad_rate_3" else f"{r[k]:.4f}" for k in keys]
            parked = f"{r['parked_stay_rate']:.3f} of {r['parked_samples']}"
            print(f"| {d} | {r['samples']} | {m} | " + " | ".join(cells) + f" | {parked} |")
    print()
    print("| data | minADE_6 / CV (target <= 0.5) | minADE_1 / CV (<= 0.9) | r_o,3 (<= 1.5 CV + 0.01) | parked stay (>= 0.9) |")
    print("|---|---|---|---|---|")
    for d in datasets:
        a, c = by.get((d, model)), by.get((d, "cv"))
        if not a or not c:
            continue
        r6 = a["minADE_6"] / c["minADE_6"]
        r1 = a["minADE_1"] / c["minADE_1"]
        limit = 1.5 * c["offroad_rate_3"] + 0.01
        ok = lambda b: "yes" if b else "no"
        print(f"| {d} | {r6:.3f} ({ok(r6 <= 0.5)}) | {r1:.3f} ({ok(r1 <= 0.9)}) | "
              f"{a['offroad_rate_3']:.4f} vs {limit:.4f} ({ok(a['offroad_rate_3'] <= limit)}) | "
              f"{a['parked_stay_rate']:.3f} ({ok(a['parked_stay_rate'] >= 0.9)}) |")


if __name__ == "__main__":
    main()
