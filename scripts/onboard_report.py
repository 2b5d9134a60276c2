#!/usr/bin/env python3
"""Markdown tables from scripts/onboard_report.sh's JSON lines: per data set and model, every
sample and the moving / parked / parked-off-map / moving-off-map groups of `catf eval --json`
(the last only in lines that have it), and the ratios to
constant velocity that the onboard-perception targets name."""
import json
import sys


def cell(v, digits=3):
    return "-" if v is None else f"{v:.{digits}f}"


def main():
    rows = [json.loads(line) for line in open(sys.argv[1]) if line.strip()]
    print("| data | model | group | samples | minADE_1 | minADE_6 | minFDE_1 | minFDE_6 | r_o,3 | parked stay | end drift (m) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        groups = [("all", "")] + [(g, g + "_") for g in ("moving", "parked", "parked_off_map", "moving_off_map")]
        for g, p in groups:
            n = r["samples"] if g == "all" else r.get(p + "samples", 0)
            if n == 0:
                continue
            ade1 = r["minADE_1"] if g == "all" else r[p + "minADE_1"]
            ade6 = r["minADE_6"] if g == "all" else r[p + "minADE_6"]
            fde1 = r["minFDE_1"] if g == "all" else r[p + "minFDE_1"]
            fde6 = r["minFDE_6"] if g == "all" else r[p + "minFDE_6"]
            ro3 = r["offroad_rate_3"] if g == "all" else r[p + "offroad_rate_3"]
            stay = r.get(p + "stay_rate") if g.startswith("parked") else None
            drift = r.get(p + "drift_m") if g.startswith("parked") else None
            print(f"| {r['dataset']} | {r['model_name']} | {g} | {n} | {cell(ade1)} | {cell(ade6)} | {cell(fde1)} | "
                  f"{cell(fde6)} | {cell(ro3, 4)} | {cell(stay)} | {cell(drift)} |")
    print()
    print("| data | model | minADE_1 / CV (<= 0.85) | minADE_6 / CV (<= 0.45) | r_o,3 vs 1.5 CV + 0.01 | parked stay (>= 0.95) | "
          "drift (<= 0.5 m) | off-map stay (>= 0.97) | ECE (<= 0.05) | NLL |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    cv = {r["dataset"]: r for r in rows if r["model_name"] == "cv"}
    for r in rows:
        c = cv.get(r["dataset"])
        if r["model_name"] == "cv" or not c:
            continue
        ok = lambda b: "yes" if b else "no"
        r1, r6 = r["minADE_1"] / c["minADE_1"], r["minADE_6"] / c["minADE_6"]
        limit = 1.5 * c["offroad_rate_3"] + 0.01
        off = r["parked_off_map_stay_rate"] if r["parked_off_map_samples"] else None
        print(f"| {r['dataset']} | {r['model_name']} | {r1:.3f} ({ok(r1 <= 0.85)}) | {r6:.3f} ({ok(r6 <= 0.45)}) | "
              f"{r['offroad_rate_3']:.4f} vs {limit:.4f} | {r['parked_stay_rate']:.3f} of {r['parked_samples']} "
              f"({ok(r['parked_stay_rate'] >= 0.95)}) | {r['parked_drift_m']:.3f} ({ok(r['parked_drift_m'] <= 0.5)}) | "
              f"{cell(off)} of {r['parked_off_map_samples']} | {r['confidence_ece']:.3f} ({ok(r['confidence_ece'] <= 0.05)}) | "
              f"{r['nll']:.1f} |")


if __name__ == "__main__":
    main()
