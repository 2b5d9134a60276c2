"""catf.filter gives what `catf filter` writes on the same predictions: the same confidences,
the same order, the same report."""

import numpy as np
import pytest

import catf
from conftest import DEMO_MAP, catf_json, read_long_csv


@pytest.mark.parametrize("lam,hard,keep", [(10.0, False, None), (10.0, True, None), (0.5, False, 3), (2.0, True, 2)])
def test_equals_the_cli(demo_index, demo_predictions, tmp_path, lam, hard, keep):
    trajectories, confidences, path = demo_predictions
    out = tmp_path / "filtered.csv"
    args = ["filter", "--map", DEMO_MAP, "--pred", path, "--out", out, "--lambda", repr(lam)]
    args += (["--hard"] if hard else []) + (["--keep", keep] if keep else [])
    cli = catf_json(*args)
    result = catf.filter(demo_index, trajectories, confidences, lam=lam, hard=hard, keep=keep)
    moved = catf.snap_to_road(demo_index, trajectories, confidences)  # what catf filter writes
    for key, value in result.report.items():
        assert value == cli[key], key
    written = read_long_csv(out)
    assert len(written) == len(trajectories)
    for a in range(len(trajectories)):
        kept = [int(k) for k in result.order[a] if k >= 0]
        assert (result.order[a, len(kept):] == -1).all()
        assert len(kept) == len(written[str(a)])
        for rank, (mode, conf, waypoints) in enumerate(written[str(a)]):
            assert mode == rank
            assert conf == result.confidences[a, kept[rank]]  # exactly: written in round-trip form
            assert np.array_equal(waypoints, moved[a, kept[rank]])
        dropped = np.setdiff1d(np.arange(trajectories.shape[1]), kept)
        assert (result.confidences[a, dropped] == 0).all()
        assert abs(result.confidences[a].sum() - 1.0) < 1e-12


def test_filter_lowers_the_offroad_rate(demo_index, demo_predictions):
    trajectories, confidences, _ = demo_predictions
    before = catf.offroad_rate(demo_index, trajectories, confidences, k=1)["offroad_rate"]
    result = catf.filter(demo_index, trajectories, confidences, threads=2)
    after = catf.offroad_rate(demo_index, trajectories, result.confidences, k=1)["offroad_rate"]
    assert after < before and result.report["agents_reordered"] > 0
    c, order, report = result  # a named tuple
    assert c.shape == order.shape == confidences.shape and order.dtype == np.int64


def test_snap_moves_waypoints_near_the_road_onto_it(demo_index, demo_predictions):
    trajectories, confidences, _ = demo_predictions
    moved = catf.snap_to_road(demo_index, trajectories, confidences, 3.0)
    assert moved.shape == trajectories.shape and moved is not trajectories
    on_before, on_after = demo_index.drivable(trajectories), demo_index.drivable(moved)
    changed = (moved != trajectories).any(axis=-1)
    assert changed.any() and not (changed & on_before).any(), "only off-road waypoints move"
    assert on_after[changed].all(), "and they land on the road"
    step = np.hypot(*(moved - trajectories)[changed].T)
    assert step.max() <= 3.0 + 1e-9
    assert np.array_equal(catf.snap_to_road(demo_index, trajectories, confidences, 0.0), trajectories)
    # With a tolerance, as catf.filter's, the waypoints it finds near the road stay (16 points
    # around each are tested, so some within it still move).
    kept = catf.snap_to_road(demo_index, trajectories, confidences, 3.0, tolerance=3.0)
    assert (kept != trajectories).any(axis=-1).sum() < changed.sum()
    # Judged on the moved waypoints, fewer hypotheses are infeasible.
    snapped = catf.filter(demo_index, trajectories, confidences)
    unsnapped = catf.filter(demo_index, trajectories, confidences, snap=0.0)
    assert snapped.report["infeasible_hypotheses"] < unsnapped.report["infeasible_hypotheses"]
    with pytest.raises(ValueError, match="snap"):
        catf.snap_to_road(demo_index, trajectories, confidences, -1.0)
    with pytest.raises(ValueError, match="snap"):
        catf.filter(demo_index, trajectories, confidences, snap=101.0)


def test_errors(demo_index, demo_predictions):
    trajectories, confidences, _ = demo_predictions
    with pytest.raises(ValueError, match="lam"):
        catf.filter(demo_index, trajectories, confidences, lam=-1.0)
    with pytest.raises(ValueError, match="keep"):
        catf.filter(demo_index, trajectories, confidences, keep=0)
    with pytest.raises(ValueError, match=r"\(N, K, T, 2\)"):
        catf.filter(demo_index, trajectories[..., :1], confidences)
    bad = trajectories.copy()
    bad[0, 0, 0, 0] = np.inf
    with pytest.raises(ValueError, match=r"trajectories\[0, 0, 0, 0\] is inf"):
        catf.filter(demo_index, bad, confidences)
