#!/usr/bin/env python3
"""The kinematic and collision rates of predictions over a whole manifest: `catf eval --pred-out`
writes one CSV for every recording of a manifest (scene ids RECORDING@FRAME); `catf feasibility`
checks one recording at a time (collisions need its tracks: the agents that stood still for
10 s). This splits the predictions by recording, runs `catf feasibility --json` on each with
its map and tracks, and prints one JSON line: the agents and hypotheses checked and, for
K = 1, 3, 6, kinematic_rate_K, collision_rate_K and offroad_rate_K, each recording weighted
by its agents (the rates are fractions of the K most confident hypotheses per agent).
  python3 scripts/feasibility_sets.py CATF PRED.csv NAME MANIFEST [MANIFEST...]"""
import collections
import json
import os
import subprocess
import sys
import tempfile


def recordings(manifest):
    """{FOLDER/STEM of each tracks file, as scene ids name it: (map path, tracks path)}."""
    out = {}
    base = os.path.dirname(manifest)
    for line in open(manifest):
        line = line.split("#")[0].strip()
        if not line:
            continue
        fields = line.split()
        tracks = os.path.join(base, fields[1])
        stem = os.path.basename(tracks)
        for suffix in (".gz", ".csv", ".xml"):
            stem = stem[: -len(suffix)] if stem.endswith(suffix) else stem
        out[os.path.basename(os.path.dirname(tracks)) + "/" + stem] = (os.path.join(base, fields[0]), tracks)
    return out


def split_by_recording(pred):
    """{the scene id before '@' (FOLDER/STEM): [CSV lines]}, and the header."""
    rows = collections.defaultdict(list)
    with open(pred) as f:
        header = f.readline()
        for line in f:
            scene = line.split(",", 1)[0].split("@")[0]
            rows[scene].append(line)
    return header, rows


def main():
    if len(sys.argv) < 5:
        sys.exit(__doc__)
    catf, pred, name = sys.argv[1:4]
    files = {}
    for manifest in sys.argv[4:]:
        files.update(recordings(manifest))
    header, rows = split_by_recording(pred)
    sums = collections.Counter()
    with tempfile.TemporaryDirectory() as tmp:
        for rec, lines in sorted(rows.items()):
            if rec not in files:
                sys.exit(f"{pred}: recording {rec} is in none of the manifests")
            part = os.path.join(tmp, rec.replace("/", "_") + ".csv")
            with open(part, "w") as f:
                f.write(header)
                f.writelines(lines)
            map_path, tracks = files[rec]
            out = subprocess.run([catf, "feasibility", "--map", map_path, "--pred", part, "--tracks", tracks, "--json"],
                                 check=True, capture_output=True, text=True).stdout
            d = json.loads(out)
            n = d["agents"]
            sums["agents"] += n
            sums["hypotheses"] += d["hypotheses"]
            for k in (1, 3, 6):
                for key in ("kinematic_rate", "collision_rate", "offroad_rate"):
                    v = d.get(f"{key}_{k}")
                    if v is not None:
                        sums[f"{key}_{k}"] += n * v
    result = {"dataset": name, "recordings": len(rows), "agents": sums["agents"], "hypotheses": sums["hypotheses"]}
    for k in (1, 3, 6):
        for key in ("kinematic_rate", "collision_rate", "offroad_rate"):
            result[f"{key}_{k}"] = sums[f"{key}_{k}"] / max(sums["agents"], 1)
    print(json.dumps(result))


if __name__ == "__main__":
    main()
