"""catf.metrics equals `catf metrics --json` exactly on the same predictions and ground truth."""

import numpy as np
import pytest

import catf
from conftest import DEMO_MAP, FILE_KEYS, catf_json, write_truth_csv


@pytest.fixture(scope="module")
def truth(demo_predictions):
    trajectories, _, _ = demo_predictions
    rng = np.random.default_rng(3)
    truth = trajectories[:, 0] + rng.normal(0.0, 0.8, size=trajectories[:, 0].shape)
    avail = np.ones(truth.shape[:2], dtype=bool)
    avail[::5, 15:] = False  # the truth ends early
    avail[1::9, 4:6] = False  # gaps
    avail[2, :] = False  # never available
    return truth, avail


def compare_with_cli(py, cli):
    assert set(py) == set(cli) - FILE_KEYS
    for key in py:
        assert py[key] == cli[key], key


@pytest.mark.parametrize("with_avail", [True, False])
def test_equals_the_cli_exactly(demo_index, demo_predictions, truth, tmp_path, with_avail):
    trajectories, confidences, path = demo_predictions
    gt, avail = truth
    truth_path = tmp_path / "truth.csv"
    write_truth_csv(truth_path, gt, avail if with_avail else None)
    cli = catf_json("metrics", "--map", DEMO_MAP, "--pred", path, "--truth", truth_path)
    py = catf.metrics(trajectories, confidences, gt, avail if with_avail else None, index=demo_index)
    compare_with_cli(py, cli)
    assert py["avail"] is with_avail
    # Without a map: the same displacement metrics and NLL, no off-road keys.
    bare = catf.metrics(trajectories, confidences, gt, avail if with_avail else None)
    assert bare == {k: v for k, v in py.items()
                    if "offroad" not in k and not k.startswith(("waypoints_", "positions_", "outside_map", "kinematic_", "collision_"))}
    assert py["kinematic_rate_3"] is None and py["collision_rate_1"] is None  # no states at t in arrays


def test_unmapped_exclude_and_other_ks(demo_index, demo_predictions, truth, tmp_path):
    trajectories, confidences, path = demo_predictions
    gt, avail = truth
    truth_path = tmp_path / "truth.csv"
    write_truth_csv(truth_path, gt, avail)
    cli = catf_json("metrics", "--map", DEMO_MAP, "--pred", path, "--truth", truth_path, "--unmapped", "exclude")
    compare_with_cli(catf.metrics(trajectories, confidences, gt, avail, index=demo_index, unmapped="exclude"), cli)
    two = catf.metrics(trajectories, confidences, gt, avail.astype(np.int8), ks=[2])
    assert set(two) == {"agents", "hypotheses", "samples", "minADE_2", "minFDE_2", "nll", "avail"}


def test_errors(demo_predictions, truth):
    trajectories, confidences, _ = demo_predictions
    gt, avail = truth
    with pytest.raises(ValueError, match=r"confidences\[0\] sum to"):
        catf.metrics(trajectories, confidences * 2, gt)
    with pytest.raises(ValueError, match=r"truth must have shape \(N, T, 2\) = \(240, 20, 2\)"):
        catf.metrics(trajectories, confidences, gt[:, :10])
    with pytest.raises(ValueError, match=r"avail must have shape \(N, T\)"):
        catf.metrics(trajectories, confidences, gt, avail[:, :3])
    twos = avail.astype(int)
    twos[4, 4] = 2
    with pytest.raises(ValueError, match=r"avail\[4, 4\] is 2"):
        catf.metrics(trajectories, confidences, gt, twos)
    nan = gt.copy()
    nan[3, 3, 0] = np.nan
    with pytest.raises(ValueError, match=r"truth\[3, 3, 0\] is nan"):
        catf.metrics(trajectories, confidences, nan)
    with pytest.raises(TypeError, match="avail"):
        catf.metrics(trajectories, confidences, gt, avail.astype(float))


def test_bool_avail_from_raw_bytes(demo_predictions, truth):
    # numpy reads any non-zero byte of a bool array as True; catf must read it so too.
    trajectories, confidences, _ = demo_predictions
    gt, avail = truth
    raw = np.frombuffer((avail.astype(np.uint8) * 7).tobytes(), dtype=bool).reshape(avail.shape)
    assert (raw == avail).all()
    assert catf.metrics(trajectories, confidences, gt, raw) == catf.metrics(trajectories, confidences, gt, avail)


def test_without_a_map_the_same_displacements_and_no_offroad_keys(demo_index, demo_predictions, truth):
    trajectories, confidences, _ = demo_predictions
    gt, avail = truth
    mapped = catf.metrics(trajectories, confidences, gt, avail, index=demo_index)
    mapless = catf.metrics(trajectories, confidences, gt, avail)
    assert not any(k.startswith(("offroad_", "outside_map", "kinematic_", "collision_")) for k in mapless)
    for key in ("minADE_1", "minADE_6", "minFDE_3", "nll", "agents", "hypotheses"):
        assert mapless[key] == mapped[key], key
