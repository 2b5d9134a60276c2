#!/usr/bin/env python3
"""The feasibility filter's trade-off on held-out locations: r_o,3 against minADE_1, per lambda.

For each test location (a manifest: one map, its recordings), predicts every sample once
(`catf eval --split all --pred-out --truth-out`), then filters those predictions with
`catf filter` at each lambda (and `--hard`) and scores them with `catf metrics` on the location's
map. Each setting's minADE/minFDE are averaged over all samples of all locations, its r_o,K pooled
over their waypoints, as `catf eval` does over several manifests. `scripts/filter_effect.py`
then says, for the default lambda, where the first hypothesis changed and whether it got better.
Writes one JSON line per setting to OUT (atomically) and prints them.

  filter_sweep.py MODEL OUT.jsonl MANIFEST... [--catf build/bin/catf] [--lambdas 0.3,1,3,10,30]
                  [--max-samples N] [--keep-files DIR]

The predictions are long CSVs of hundreds of MB a location; they are deleted as soon as they are
scored unless --keep-files names a folder to keep them in.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

import catf_manifests

# catf metrics' keys (averaged over agents); r_o,K is pooled over waypoints.
METRICS = {"minADE_1": "minADE_1", "minADE_3": "minADE_3", "minADE_6": "minADE_6", "minFDE_1": "minFDE_1"}


def manifest_map(manifest):
    """The map of a one-location manifest (its first entry's)."""
    pairs = catf_manifests.entries(manifest)
    if not pairs:
        sys.exit(f"filter_sweep: {manifest}: no data line")
    return pairs[0][0]


def run_json(cmd):
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def location(args, manifest, work):
    """Every setting's metrics on one location, and the filter_effect lines of the default."""
    name = os.path.splitext(os.path.basename(manifest))[0]
    pred, truth = os.path.join(work, name + ".pred.csv"), os.path.join(work, name + ".truth.csv")
    cmd = [args.catf, "eval", "--data", manifest, "--model", args.model, "--split", "all", "--threads", "1",
           "--pred-out", pred, "--truth-out", truth, "--json"]
    if args.max_samples:
        cmd += ["--max-samples", str(args.max_samples)]
    print(f"filter_sweep: {name}: predicting", file=sys.stderr, flush=True)
    samples = run_json(cmd)["samples"]
    map_file, results = manifest_map(manifest), {}
    default = os.path.join(work, f"{name}.lambda=10.csv")  # filter_effect's filtered side
    settings = [("none", None)] + [(f"lambda={l:g}", ["--lambda", f"{l:g}"]) for l in args.lambdas]
    settings.append(("hard", ["--hard"]))
    for label, flags in settings:
        scored = pred
        if flags is not None:
            scored = os.path.join(work, f"{name}.{label}.csv")
            subprocess.run([args.catf, "filter", "--map", map_file, "--pred", pred, "--out", scored] + flags,
                           check=True, capture_output=True)
        results[label] = run_json([args.catf, "metrics", "--map", map_file, "--pred", scored, "--truth", truth,
                                   "--json"])
        if scored not in (pred, default) and not args.keep_files:
            os.remove(scored)  # hundreds of MB a location
    effect = subprocess.run([sys.executable, os.path.join(os.path.dirname(__file__), "filter_effect.py"), pred,
                             default, truth], check=True, capture_output=True, text=True).stdout
    if not args.keep_files:
        for f in (pred, truth, default):
            os.remove(f)
    return name, samples, results, [json.loads(l) for l in effect.splitlines()]


def main():
    p = argparse.ArgumentParser()
    p.add_argument("model")
    p.add_argument("out")
    p.add_argument("manifests", nargs="+")
    p.add_argument("--catf", default="build/bin/catf")
    p.add_argument("--lambdas", default="0.3,1,3,10,30", type=lambda s: [float(x) for x in s.split(",")])
    p.add_argument("--max-samples", type=int, default=0)
    p.add_argument("--keep-files", default="")
    args = p.parse_args()
    if 10.0 not in args.lambdas:
        args.lambdas.append(10.0)  # filter_effect compares the default
    work = args.keep_files or tempfile.mkdtemp(prefix="filter_sweep.")
    os.makedirs(work, exist_ok=True)
    per_location = [location(args, m, work) for m in args.manifests]
    if not args.keep_files:
        os.rmdir(work)
    total = sum(samples for _, samples, _, _ in per_location)
    for name, samples, r, _ in per_location:  # eval's samples are the agents metrics scored
        if r["none"]["agents"] != samples:
            sys.exit(f"filter_sweep: {name}: eval scored {samples} samples, metrics {r['none']['agents']} agents")
    lines = []
    for label in per_location[0][2]:
        row = {"model": args.model, "setting": label, "samples": total,
               "locations": [name for name, _, _, _ in per_location]}
        for key, source in METRICS.items():
            row[key] = round(sum(r[label][source] * r[label]["agents"] for _, _, r, _ in per_location) / total, 5)
        for k in (1, 3):
            off = sum(r[label][f"offroad_waypoints_{k}"] for _, _, r, _ in per_location)
            row[f"offroad_rate_{k}"] = round(off / sum(r[label][f"waypoints_{k}"] for _, _, r, _ in per_location), 6)
        lines.append(row)
    for name, _, _, effect in per_location:
        for e in effect:
            lines.append({"model": args.model, "setting": "lambda=10", "location": name, "filter_effect": e})
    tmp = args.out + ".tmp"
    with open(tmp, "w") as f:
        f.writelines(json.dumps(l) + "\n" for l in lines)
    os.replace(tmp, args.out)
    for l in lines:
        print(json.dumps(l))


if __name__ == "__main__":
    main()
