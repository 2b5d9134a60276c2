"""Shared fixtures of the Python suites: where the CLI and the data are, predictions in numpy and
the same predictions as the CLI reads them (long CSV, numbers written so they read back exactly).

ctest sets CATF_SOURCE_DIR, CATF_BIN_DIR, CATF_BUILD_DIR and CATF_SHARED_DATA; run by hand from
the checkout they default to the build tree:
    PYTHONPATH=build/python /usr/bin/python3 -m pytest tests/python
"""

import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

import catf

SOURCE = Path(os.environ.get("CATF_SOURCE_DIR", Path(__file__).resolve().parents[2]))
BUILD = Path(os.environ.get("CATF_BUILD_DIR", SOURCE / "build"))
BIN = Path(os.environ.get("CATF_BIN_DIR", BUILD / "bin"))
SHARED = Path(os.environ.get("CATF_SHARED_DATA", SOURCE.parent / "shared" / "data"))
DEMO_MAP = SOURCE / "data" / "maps" / "demo_town.geojson"
# Keys of the CLI's --json that name its input files: the Python results have no files.
FILE_KEYS = {"map", "pred", "truth", "format"}


def run_catf(*args):
    """Runs build/bin/catf with args; returns stdout (fails the test on a non-zero exit)."""
    done = subprocess.run([str(BIN / "catf"), *map(str, args)], capture_output=True, text=True)
    assert done.returncode == 0, f"catf {' '.join(map(str, args))} failed:\n{done.stderr}"
    return done.stdout


def catf_json(*args):
    """The one-line --json answer of a catf command, parsed (numbers read back exactly)."""
    return json.loads(run_catf(*args, "--json"))


def shared(relative):
    """A path in the shared data beside the checkout, or a skip saying it is absent."""
    path = SHARED / relative
    if not path.exists():
        pytest.skip(f"needs {path} (the real data in ../shared/data beside the checkout), absent here")
    return path


def random_predictions(extent, agents, hypotheses, steps, seed=1):
    """Random-walk hypotheses over the map's extent (some off-road, some beyond the extent) and
    confidences summing to 1, with ties (uniform agents) to exercise the order."""
    rng = np.random.default_rng(seed)
    min_x, min_y, max_x, max_y = extent
    start = rng.uniform([min_x - 10, min_y - 10], [max_x + 10, max_y + 10], size=(agents, 1, 1, 2))
    step = rng.normal(0.0, 1.5, size=(agents, hypotheses, steps, 2))
    trajectories = start + np.cumsum(step, axis=2)
    confidences = rng.uniform(0.0, 1.0, size=(agents, hypotheses))
    confidences[::7] = 1.0  # ties
    confidences /= confidences.sum(axis=1, keepdims=True)
    return trajectories, confidences


def write_long_csv(path, trajectories, confidences):
    """The long prediction CSV, agent i named str(i); repr() writes each double exactly."""
    n, k, t, _ = trajectories.shape
    lines = ["scene_id,agent_id,mode,confidence,step,x,y"]
    for a in range(n):
        for m in range(k):
            c = repr(float(confidences[a, m]))
            for s in range(t):
                x, y = trajectories[a, m, s]
                lines.append(f"s,{a},{m},{c},{s + 1},{float(x)!r},{float(y)!r}")
    Path(path).write_text("\n".join(lines) + "\n")


def write_truth_csv(path, truth, avail=None):
    """Ground truth scene_id,agent_id,step,x,y[,avail] for the agents of write_long_csv."""
    n, t, _ = truth.shape
    lines = ["scene_id,agent_id,step,x,y" + (",avail" if avail is not None else "")]
    for a in range(n):
        for s in range(t):
            x, y = truth[a, s]
            row = f"s,{a},{s + 1},{float(x)!r},{float(y)!r}"
            lines.append(row + (f",{int(avail[a, s])}" if avail is not None else ""))
    Path(path).write_text("\n".join(lines) + "\n")


def read_long_csv(path):
    """The long CSV read back: {agent: [(mode, confidence, (T, 2) waypoints), ...]} in file order."""
    agents = {}
    with open(path) as f:
        next(f)
        for line in f:
            _, agent, mode, conf, step, x, y = line.rstrip("\n").split(",")
            modes = agents.setdefault(agent, {})
            modes.setdefault(int(mode), (float(conf), []))[1].append((float(x), float(y)))
    return {a: [(m, c, np.array(w)) for m, (c, w) in modes.items()] for a, modes in agents.items()}


@pytest.fixture(scope="session")
def demo_map():
    return catf.load_map(str(DEMO_MAP))


@pytest.fixture(scope="session")
def demo_index(demo_map):
    return catf.GridIndex.build(demo_map)


@pytest.fixture(scope="session")
def demo_predictions(demo_map, tmp_path_factory):
    """(trajectories, confidences, csv path): 240 agents, 6 hypotheses of 20 steps on the demo town."""
    trajectories, confidences = random_predictions(demo_map.extent, 240, 6, 20)
    path = tmp_path_factory.mktemp("pred") / "pred.csv"
    write_long_csv(path, trajectories, confidences)
    return trajectories, confidences, path


@pytest.fixture(scope="session")
def town(tmp_path_factory):
    """A small synthetic town from `catf generate`: (map path, tracks path)."""
    out = tmp_path_factory.mktemp("town")
    run_catf("generate", "--out", out, "--duration", 20, "--vehicles", 16)
    return out / "map.geojson", out / "tracks.csv"
