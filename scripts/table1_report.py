#!/usr/bin/env python3
"""Merges table1.sh's runs (RUNS/*.json, one per data set, row and seed) into
OUT/results.json (the issue's format: mean and standard deviation over the seeds of every
metric) and OUT/results.md (the tables, the paper's claims judged against the spread, the
commands, the machine, the run time) with docs/table1_findings.md, the hand-written reading of the
numbers, appended. Rows without runs yet are listed as missing.

  table1_report.py RUNS OUT MANIFESTS "TRAIN LOCATIONS" "TEST LOCATIONS" TOWN_MINUTES REAL_MINUTES
"""
import datetime
import glob
import json
import math
import os
import platform
import subprocess
import sys

import catf_manifests

runs_dir, out, manifests, train_locations, test_locations, town_minutes, real_minutes = sys.argv[1:8]
SHARED = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "shared", "data"))
ROWS = ["cv", "mtp", "trajectron", "resnet50", "tf", "tf_offroad", "catf_no_offroad", "catf", "catf_l"]
NAMES = {"cv": "Constant velocity", "mtp": "MTP", "trajectron": "Trajectron",
         "resnet50": "l5kit raster CNN (cpu preset: resnet_tiny, not ResNet-50)", "tf": "TF",
         "tf_offroad": "TF w/ off-road loss", "catf_no_offroad": "CATF w/o off-road loss", "catf": "CATF",
         "catf_l": "CATF_l", "tf_offroad_w1000": "TF w/ off-road loss, fixed weight 1000 (diagnostic)",
         "catf_unknown_outside": "CATF, unknown beyond the map and cropped rasters (diagnostic)"}
# Diagnostic rows: shown (and contrasted) when they have runs, never listed as missing.
DIAGNOSTICS = ["tf_offroad_w1000", "catf_unknown_outside"]
VAL_METRICS = ["minADE_1", "minADE_6", "offroad_rate_3"]  # of the best epoch's validation (real data only)
METRICS = ["minADE_1", "minADE_3", "minADE_6", "minFDE_1", "minFDE_3", "minFDE_6", "offroad_rate_3", "nll",
           "parked_stay_rate"]  # the last: of the parked agents, those whose most confident hypothesis stays


def sh(command):
    return subprocess.run(["sh", "-c", command], capture_output=True, text=True).stdout.strip()


def recordings(locations):
    """The manifests' recordings as {"map", "tracks"} relative to ../shared/data."""
    out_list = []
    for location in locations.split():
        for map_path, tracks in catf_manifests.entries(os.path.join(manifests, location + ".txt")):
            out_list.append({"map": os.path.relpath(map_path, SHARED), "tracks": os.path.relpath(tracks, SHARED)})
    return out_list


def mean(values):
    return sum(values) / len(values) if values else 0.0


def stats(values):
    n, m = len(values), mean(values)
    std = math.sqrt(sum((v - m) ** 2 for v in values) / (n - 1)) if n > 1 else 0.0
    return {"mean": m, "std": std}


def judged(*rows):
    """A contrast is judged only when every row in it has several seeds."""
    return min(len(r["seeds"]) for r in rows) > 1


runs = [json.load(open(p)) for p in sorted(glob.glob(os.path.join(runs_dir, "*.json")))]
datasets = [
    {"name": "town", "kind": "synthetic", "generator": "catf's synthetic town, seed 1 (4 x 4 blocks, 600 s, 80 vehicles)",
     "train": [], "test": []},
    {"name": "interaction", "kind": "real", "train": recordings(train_locations), "test": recordings(test_locations),
     "train_split": "the train recordings are dealt out whole 70/15/15 to train, validation and test (--split-seed 0); "
                    "the models train on the 70 % and validate on the 15 %; test is every sample of the test recordings"},
]
LOCATION_METRICS = ["minADE_1", "minADE_6", "offroad_rate_3", "outside_map_rate_3"]
rows, by_location = [], []
for d in datasets:
    for model in ROWS + DIAGNOSTICS:
        for filtered in (False, True):
            mine = sorted((r for r in runs if r["dataset"] == d["name"] and r["model"] == model), key=lambda r: r["seed"])
            if not mine:
                continue
            evals = [r["evals"][1 if filtered else 0] for r in mine]
            trains = [r["train"] for r in mine if r["train"]]
            epochs = [t["report"]["epochs_run"] for t in trains] or [0]
            seen = [t["report"]["train_samples"] for t in trains] or [0]
            row = {"dataset": d["name"], "model": model, "filter": filtered, "preset": "cpu",
                   "seeds": [r["seed"] for r in mine], "samples": evals[0]["samples"],
                   "machines": [r.get("machine", "not recorded") for r in mine],  # per seed
                   "train_minutes": mean([t["report"]["seconds"] for t in trains]) / 60.0,
                   "train_samples": trains[0]["train_samples"] if trains else 0,
                   "epochs": mean(epochs), "samples_seen": mean(seen),
                   "epochs_range": [min(epochs), max(epochs)], "samples_seen_range": [min(seen), max(seen)]}
            for m in METRICS:
                row[m] = stats([e[m] for e in evals])
            # The best epoch's validation (recordings of the training locations, so maps the model trained
            # on; unfiltered): where a held-out verdict differs, it says whether the map was the difference.
            val = [t["report"]["best"] for t in trains if t["report"].get("best")]
            if d["kind"] == "real" and not filtered and len(val) == len(mine):
                for m in VAL_METRICS:  # a one-hypothesis model's validation has no K = 3 or 6
                    if all(m in v for v in val):
                        row["val_" + m] = stats([v[m] for v in val])
                row["val_samples"] = val[0]["samples"]
            # Per seed (in the order of "seeds"), for the paired contrast of a model with and without the filter.
            row["per_seed"] = {m: [e[m] for e in evals] for m in ("minADE_1", "minADE_6", "offroad_rate_3")}
            rows.append(row)
            # Each test location alone (real data: runs' by_location), where every seed has it.
            for location in test_locations.split() if d["kind"] == "real" else []:
                here = [next((e for e in r.get("by_location", []) if e["location"] == location
                              and e["filter"] == filtered), None) for r in mine]
                if None in here:
                    continue
                place = {"dataset": d["name"], "model": model, "filter": filtered, "location": location,
                         "seeds": row["seeds"], "samples": here[0]["samples"]}
                for m in LOCATION_METRICS:
                    place[m] = stats([e[m] for e in here])
                by_location.append(place)
cpu = sh("lscpu | sed -n 's/^Model name: *//p'")
machine = f"{platform.node()}: {cpu}, {sh('nproc')} cores"
os.makedirs(out, exist_ok=True)
with open(os.path.join(out, "results.json.tmp"), "w") as f:
    json.dump({"machine": machine, "datasets": datasets, "rows": rows, "by_location": by_location}, f, indent=1)
os.replace(os.path.join(out, "results.json.tmp"), os.path.join(out, "results.json"))


def find(dataset, model, filtered=False):
    return next((r for r in rows if r["dataset"] == dataset and r["model"] == model and r["filter"] == filtered), None)


def se(row, metric):  # the standard error of a row's mean
    return row[metric]["std"] / math.sqrt(len(row["seeds"]))


def contrast(a, b, metric):
    """b - a and whether it is beyond two standard errors of the difference (see judged)."""
    diff = b[metric]["mean"] - a[metric]["mean"]
    spread = 2.0 * math.sqrt(se(a, metric) ** 2 + se(b, metric) ** 2)
    return diff, spread, abs(diff) > spread


def paired(a, b, metric):
    """The mean and spread (two standard errors) of b - a over the seeds both rows share."""
    diffs = [y - x for x, y in zip(a["per_seed"][metric], b["per_seed"][metric])]
    s = stats(diffs)
    return s["mean"], 2.0 * s["std"] / math.sqrt(len(diffs)), len(diffs)


def filter_claim(model, a, b):
    """The filter lowers r_o,3 at little minADE_1 cost: paired over the seeds (the same models,
    filtered or not). Little cost: minADE_1 up by at most 2 %, spread included."""
    d_off, s_off, n = paired(a, b, "offroad_rate_3")
    d_ade, s_ade, _ = paired(a, b, "minADE_1")
    if not judged(a):
        verdict = "one seed, not judged"
    elif d_off < 0 and -d_off > s_off:
        verdict = "holds" if d_ade + s_ade <= 0.02 * a["minADE_1"]["mean"] else "lowers r_o,3, at a minADE_1 cost"
    else:
        verdict = "does not lower r_o,3 beyond the spread"
    return (f"- The filter on {NAMES[model]}: r_o,3 {a['offroad_rate_3']['mean']:.4f} -> "
            f"{b['offroad_rate_3']['mean']:.4f} ({d_off:+.4f} ± {s_off:.4f}), minADE_1 {a['minADE_1']['mean']:.3f} -> "
            f"{b['minADE_1']['mean']:.3f} ({d_ade:+.3f} ± {s_ade:.3f}), paired over {n} seed{'s' if n > 1 else ''}: "
            f"**{verdict}**.")


def offroad_contrast(a, b, metric, seeds):
    """'A -> B (diff, spread[; seeds]): **verdict**.' for an off-road rate of two rows."""
    diff, spread, real = contrast(a, b, metric)
    verdict = (("lower" if diff < 0 else "higher") if real else "no difference beyond the spread") \
        if judged(a, b) else "one seed, not judged"
    counts = f"; seeds {len(a['seeds'])} and {len(b['seeds'])}" if seeds else ""
    return (f"{a[metric]['mean']:.4f} -> {b[metric]['mean']:.4f} ({diff:+.4f}, spread ±{spread:.4f}{counts}): "
            f"**{verdict}**.")


def still_to_run(dataset):
    """The runs the script would still make for this data set (every row, the seeds of SEEDS)."""
    seeds = [int(x) for x in os.environ.get("SEEDS", "1 2 3").split()]
    todo = []
    for model in ROWS:
        done = {r["seed"] for r in runs if r["dataset"] == dataset and r["model"] == model}
        left = [x for x in (seeds[:1] if model == "cv" else seeds) if x not in done]  # cv: nothing random
        if left:
            todo.append(f"{NAMES[model]} seed{'s' if len(left) > 1 else ''} {', '.join(map(str, left))}")
    if not todo:
        return f"Every row has seeds {', '.join(map(str, seeds))}."
    return f"Still to run for seeds {', '.join(map(str, seeds))} of every row: {'; '.join(todo)}."


def machines_line(dataset):
    """Where the runs ran, and the rows whose seeds ran on different machines (fewer samples in the
    same minutes on a slower one)."""
    mine = [r for r in rows if r["dataset"] == dataset and not r["filter"] and r["train_minutes"]]
    names = sorted({m for r in mine for m in r["machines"]})
    if len(names) < 2:
        return ["", f"Every training ran on {names[0]}."] if names else []
    mixed = [f"{NAMES[r['model']]} (" + ", ".join(f"seed {s}: {m}" for s, m in zip(r["seeds"], r["machines"])) + ")"
             for r in mine if len(set(r["machines"])) > 1]
    return ["", f"The trainings ran on {len(names)} machines ({'; '.join(names)}). "
            + (f"Rows whose seeds differ in machine: {'; '.join(mixed)}." if mixed else "No row mixes them.")]


def location_table(dataset):
    """Markdown lines: every row with by_location results, each test location's metrics side by side."""
    places = test_locations.split()
    mine = [r for r in by_location if r["dataset"] == dataset]
    if not mine:
        return []
    short = {m: m.split("_")[-1] for m in places}  # DR_USA_Intersection_EP1 -> EP1
    heads = [f"{short[p]} {h}" for p in places for h in ("minADE_1", "minADE_6", "r_o,3", "outside the map (K=3)")]
    lines = ["### Location by location", "", "The same models on each held-out location alone (`catf eval --data "
             "data/manifests/LOCATION.txt ... --split all`); samples: " +
             ", ".join(f"{short[p]} {next(r['samples'] for r in mine if r['location'] == p):,}" for p in places
                       if any(r["location"] == p for r in mine)) + ".", "",
             "| model | filter | seeds | " + " | ".join(heads) + " |", "|---" * (3 + len(heads)) + "|"]
    for model in ROWS + DIAGNOSTICS:
        for filtered in (False, True):
            cells = {r["location"]: r for r in mine if r["model"] == model and r["filter"] == filtered}
            if len(cells) != len(places) or (filtered and model == "cv"):
                continue
            first = cells[places[0]]
            lines.append(f"| {NAMES[model]} | {'yes' if filtered else 'no'} | {len(first['seeds'])} | " + " | ".join(
                cell(cells[p], m, 3 if m.startswith("min") else 4) for p in places for m in LOCATION_METRICS) + " |")
    return lines + [""]


def cell(row, metric, digits=3):
    v = row[metric]
    return f"{v['mean']:.{digits}f} ± {v['std']:.{digits}f}" if len(row["seeds"]) > 1 else f"{v['mean']:.{digits}f}"


lines = ["# Table 1 on our data", "",
         f"Written by `bash scripts/table1.sh` (scripts/table1_report.py) on {datetime.date.today()}, {machine}. "
         "Every learned row is the cpu preset, trained with one libtorch thread per run (two runs side by side), "
         f"until the epoch that passes {town_minutes} minutes (town) or {real_minutes} minutes (real), the best "
         "validation epoch kept. Values are mean ± standard deviation over the seeds listed; minADE/minFDE in "
         "metres over the K most confident hypotheses, r_o,3 the off-road rate of eq. 12 over the 3 most confident, "
         "NLL l5kit's, parked stay the fraction of parked cars (under 0.5 m/s, truly moving less than 1 m) whose most "
         "confident hypothesis ends within 2 m of them. The filter is `--filter` (exp(-10 x off-road fraction)). `docs/results.json` has every "
         "number.", ""]
for d in datasets:
    title = ("Synthetic town (seed 1): trained on its train split, tested on its test split" if d["name"] == "town" else
             f"Real traffic: trained on {len(d['train'])} recordings ({train_locations}), tested on every sample of "
             f"{len(d['test'])} recordings of locations never trained on ({test_locations})")
    mine = [r for r in runs if r["dataset"] == d["name"]]
    hours = sum(r["seconds"] for r in mine) / 3600.0
    lines += [f"## {title}", "", f"{len(mine)} runs so far, {hours:.1f} hours of run time in all (training and "
              "both evaluations; two runs at a time).", "",
              "| model | filter | seeds | samples | minADE_1 | minADE_3 | minADE_6 | minFDE_1 | minFDE_6 | r_o,3 | NLL | parked stay | trained |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for model in ROWS + DIAGNOSTICS:
        for filtered in (False, True):
            r = find(d["name"], model, filtered)
            if not r:
                if not filtered and model in ROWS:
                    lines.append(f"| {NAMES[model]} | | missing | | | | | | | | | | |")
                continue
            e0, e1 = r["epochs_range"]
            s0, s1 = (v / 1e6 for v in r["samples_seen_range"])
            trained = (f"{r['train_minutes']:.1f} min, {e0 if e0 == e1 else f'{e0}-{e1}'} epochs, "
                       f"{f'{s0:.2f}' if s0 == s1 else f'{s0:.2f}-{s1:.2f}'} M samples seen (of {r['train_samples']:,})"
                       if r["train_minutes"] and not filtered else "-")
            lines.append(f"| {NAMES[model]} | {'yes' if filtered else 'no'} | {len(r['seeds'])} | {r['samples']:,} | "
                         + " | ".join(cell(r, m) for m in ["minADE_1", "minADE_3", "minADE_6", "minFDE_1", "minFDE_6"])
                         + f" | {cell(r, 'offroad_rate_3', 4)} | {cell(r, 'nll', 1)} | {cell(r, 'parked_stay_rate', 2)} | {trained} |")
    lines += machines_line(d["name"])
    lines += ["", "The paper's claims, judged against the spread (a difference counts when it exceeds two standard "
              "errors of the difference of the means):", ""]
    cv, catf = find(d["name"], "cv"), find(d["name"], "catf")
    if cv and catf:
        ratio = catf["minADE_6"]["mean"] / cv["minADE_6"]["mean"]
        spread = 2.0 * se(catf, "minADE_6")  # constant velocity has no spread: nothing random in it
        real = cv["minADE_6"]["mean"] - catf["minADE_6"]["mean"] > spread
        verdict = ("holds" if real and ratio <= 0.5 else "does not hold") if judged(catf) else "one seed, not judged"
        lines.append(f"- CATF far below constant velocity (paper: minADE_6 1.64 vs 4.72, 0.35x): "
                     f"{catf['minADE_6']['mean']:.3f} vs {cv['minADE_6']['mean']:.3f} ({ratio:.2f}x; spread "
                     f"±{spread:.3f}; minADE_1 {catf['minADE_1']['mean']:.3f} vs {cv['minADE_1']['mean']:.3f}): "
                     f"**{verdict}** (far: at most half, beyond the spread).")
    for without, with_ in (("tf", "tf_offroad"), ("catf_no_offroad", "catf"), ("tf", "tf_offroad_w1000")):
        a, b = find(d["name"], without), find(d["name"], with_)
        if a and b:
            lines.append(f"- The off-road loss lowers r_o,3 (paper 0.13 to 0.07), {NAMES[without]} -> {NAMES[with_]}: "
                         f"{offroad_contrast(a, b, 'offroad_rate_3', True)}")
            if "val_offroad_rate_3" in a and "val_offroad_rate_3" in b:
                lines.append(f"  - The same on maps it trained on (the best epoch's validation: {a['val_samples']:,} "
                             f"samples, strided, of the training locations' validation recordings): "
                             f"{offroad_contrast(a, b, 'val_offroad_rate_3', False)}")
    a, b = find(d["name"], "catf"), find(d["name"], "catf_l")
    if a and b:
        diff, spread, real = contrast(a, b, "minADE_6")
        verdict = (("CATF_l " + ("better" if diff < 0 else "worse")) if real else "as accurate (within the spread)") \
            if judged(a, b) else "one seed, not judged"
        lines.append(f"- CATF_l as accurate as CATF: minADE_6 {a['minADE_6']['mean']:.3f} vs {b['minADE_6']['mean']:.3f} "
                     f"({diff:+.3f}, spread ±{spread:.3f}; seeds {len(a['seeds'])} and {len(b['seeds'])}): **{verdict}**.")
    for model in ROWS + DIAGNOSTICS:
        a, b = find(d["name"], model), find(d["name"], model, True)
        if a and b and model != "cv" and a["minADE_1"]["mean"] != a["minADE_6"]["mean"]:
            lines.append(filter_claim(model, a, b))
    lines += [still_to_run(d["name"]), ""] + location_table(d["name"])
missing = [m for m in ROWS if not any(r["model"] == m for r in rows)]
if missing:
    lines += [f"Rows without runs yet: {', '.join(NAMES[m] for m in missing)}.", ""]
findings = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "docs", "table1_findings.md")
if os.path.exists(findings):  # the hand-written part: what the numbers mean and what was tried
    lines += [open(findings).read().rstrip(), ""]
lines += ["## Commands", "", "```", "bash scripts/setup.sh", "bash scripts/table1.sh   # again until every run is there",
          "```", "", "Each run, as the script runs it (`data/manifests/LOCATION.txt`; the town needs no data flags):", "",
          "```", "catf train [--data TRAIN.txt]... --kind KIND [--offroad-loss|--no-offroad-loss] --seed S --threads 1 "
          "--max-minutes M --epochs 100 --warmup-epochs 1 --val-limit 5000 --out MODEL",
          "catf eval [--data TEST.txt]... --model MODEL|cv --split test|all [--filter] --threads 1 --json", "```", ""]
with open(os.path.join(out, "results.md.tmp"), "w") as f:
    f.write("\n".join(lines))
os.replace(os.path.join(out, "results.md.tmp"), os.path.join(out, "results.md"))
print(f"table1: {len(runs)} runs merged into {out}/results.md and {out}/results.json", file=sys.stderr)
