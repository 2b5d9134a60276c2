#!/usr/bin/env python3
"""The recorded futures' own kinematic and collision rates over a whole manifest (issue 35: a
recorded trajectory is feasible by definition, so these say how often the checks are wrong).
`catf eval --truth-out` writes every sample's recorded future (scene ids RECORDING@FRAME); this
gives each as a one-hypothesis prediction, splits them by recording, runs `catf feasibility
--json` on each with its map and tracks, and prints one JSON line: the agents checked and
kinematic_rate_1, collision_rate_1 and offroad_rate_1, each recording weighted by its agents.
  python3 scripts/recorded_feasibility.py CATF TRUTH.csv NAME MANIFEST [MANIFEST...]
$CATF_FEASIBILITY_FLAGS (e.g. "--stationary-for 20") go to catf feasibility."""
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


def split_by_recording(truth):
    """{the scene id before '@' (FOLDER/STEM): [prediction CSV lines, mode 0, confidence 1]}, and
    the predictions' header; truth rows are scene_id,agent_id,step,x,y,avail (unavailable steps
    left out: catf feasibility reads a hypothesis of the steps given)."""
    rows = collections.defaultdict(list)
    with open(truth) as f:
        f.readline()
        for line in f:
            scene, agent, step, x, y, avail = line.rstrip("\n").split(",")
            if avail != "1":
                sys.exit(f"{truth}: a recorded future with a gap (give eval no --gaps)")
            rows[scene.split("@")[0]].append(f"{scene},{agent},0,1,{step},{x},{y}\n")
    return "scene_id,agent_id,mode,confidence,step,x,y\n", rows


def main():
    if len(sys.argv) < 5:
        sys.exit(__doc__)
    catf, truth, name = sys.argv[1:4]
    files = {}
    for manifest in sys.argv[4:]:
        files.update(recordings(manifest))
    header, rows = split_by_recording(truth)
    sums = collections.Counter()
    with tempfile.TemporaryDirectory() as tmp:
        for rec, lines in sorted(rows.items()):
            if rec not in files:
                sys.exit(f"{truth}: recording {rec} is in none of the manifests")
            part = os.path.join(tmp, rec.replace("/", "_") + ".csv")
            with open(part, "w") as f:
                f.write(header)
                f.writelines(lines)
            map_path, tracks = files[rec]
            out = subprocess.run([catf, "feasibility", "--map", map_path, "--pred", part, "--tracks", tracks, "--json"]
                                 + os.environ.get("CATF_FEASIBILITY_FLAGS", "").split(),
                                 check=True, capture_output=True, text=True).stdout
            d = json.loads(out)
            n = d["agents"]
            sums["agents"] += n
            for key in ("kinematic_rate_1", "collision_rate_1", "offroad_rate_1"):
                sums[key] += n * d[key]
    result = {"dataset": name, "recordings": len(rows), "futures": sums["agents"]}
    for key in ("kinematic_rate_1", "collision_rate_1", "offroad_rate_1"):
        result[key] = sums[key] / max(sums["agents"], 1)
    print(json.dumps(result))


if __name__ == "__main__":
    main()
