"""examples/python run and say what they should."""

import subprocess
import sys

import numpy as np
import pytest

from conftest import SOURCE

EXAMPLES = SOURCE / "examples" / "python"


def run(script, *args):
    done = subprocess.run([sys.executable, str(EXAMPLES / script), *map(str, args)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_offroad_and_filter(tmp_path):
    out = run("offroad_and_filter.py", "--out", tmp_path / "filtered.npz")
    assert "r_o,3 = " in out and "r_o,3 after the filter" in out
    saved = np.load(tmp_path / "filtered.npz")
    assert saved["confidences"].shape == saved["order"].shape
    # Its own predictions read back from an .npz give the same answer.
    np.savez(tmp_path / "pred.npz", trajectories=np.zeros((3, 2, 4, 2)), confidences=np.full((3, 2), 0.5))
    assert "3 agents, 2 hypotheses of 4 steps" in run("offroad_and_filter.py", "--pred", tmp_path / "pred.npz")


def test_plot_predictions(town, tmp_path):
    pytest.importorskip("matplotlib", reason="the plotting example needs python3-matplotlib (scripts/setup.sh)")
    map_path, tracks_path = town
    png = tmp_path / "predictions.png"
    out = run("plot_predictions.py", "--map", map_path, "--tracks", tracks_path, "--frame", 60, "--agent", 3,
              "--out", png)
    assert "wrote" in out and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    cv = tmp_path / "cv.png"
    run("plot_predictions.py", "--map", map_path, "--tracks", tracks_path, "--frame", 60, "--model", "cv", "--out", cv)
    assert cv.stat().st_size > 10_000
