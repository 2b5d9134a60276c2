"""catf.offroad_rate equals `catf offroad-rate --json` exactly on the same predictions; per-agent
and per-step arrays equal --per-agent/--per-step; input errors; a big array against numpy."""

import numpy as np
import pytest

import catf
from conftest import DEMO_MAP, FILE_KEYS, catf_json, random_predictions, run_catf, shared, write_long_csv


def compare_with_cli(py, cli):
    assert set(py) == set(cli) - FILE_KEYS
    for key in py:
        if key != "query_ms":
            assert py[key] == cli[key], key  # exactly: the same doubles from the same library call


@pytest.mark.parametrize("k", [1, 3, 6, 10])
@pytest.mark.parametrize("unmapped", ["count", "exclude"])
def test_equals_the_cli_exactly(demo_index, demo_predictions, k, unmapped):
    trajectories, confidences, path = demo_predictions
    py = catf.offroad_rate(demo_index, trajectories, confidences, k=k, unmapped=unmapped)
    cli = catf_json("offroad-rate", "--map", DEMO_MAP, "--pred", path, "--k", k, "--unmapped", unmapped)
    compare_with_cli(py, cli)
    assert 0 < py["offroad_rate"] < 1 and py["outside_waypoints"] > 0


def test_per_agent_and_per_step_equal_the_cli_files(demo_index, demo_predictions, tmp_path):
    trajectories, confidences, path = demo_predictions
    py = catf.offroad_rate(demo_index, trajectories, confidences, k=3, per_agent=True, per_step=True)
    run_catf("offroad-rate", "--map", DEMO_MAP, "--pred", path, "--k", 3,
             "--per-agent", tmp_path / "agents.csv", "--per-step", tmp_path / "steps.csv")
    agents = np.genfromtxt(tmp_path / "agents.csv", delimiter=",", names=True, dtype=None, encoding=None)
    steps = np.genfromtxt(tmp_path / "steps.csv", delimiter=",", names=True)
    for column in ("hypotheses", "waypoints", "offroad_waypoints", "offroad_rate"):
        assert np.array_equal(py["per_agent"][column], agents[column]), column
    assert np.array_equal(agents["agent_id"], np.arange(len(trajectories)))
    for column in ("waypoints", "offroad_waypoints", "offroad_rate"):
        assert np.array_equal(py["per_step"][column], steps[column]), column
    assert py["per_agent"]["outside_waypoints"].sum() == py["outside_waypoints"]
    assert len(py["per_step"]["waypoints"]) == trajectories.shape[2]


def test_threads_and_input_forms_agree(demo_index, demo_predictions):
    trajectories, confidences, _ = demo_predictions
    one = catf.offroad_rate(demo_index, trajectories, confidences)
    one.pop("query_ms")
    for result in (
        catf.offroad_rate(demo_index, trajectories, confidences, threads=2),
        catf.offroad_rate(demo_index, trajectories, confidences, threads=0),
        catf.offroad_rate(demo_index, np.asfortranarray(trajectories), confidences.tolist()),
        catf.offroad_rate(demo_index, trajectories[::-1][::-1], np.ascontiguousarray(confidences.T).T),
    ):
        result.pop("query_ms")
        assert result == one


def test_input_errors(demo_index, demo_predictions):
    trajectories, confidences, _ = demo_predictions
    with pytest.raises(ValueError, match=r"\(N, K, T, 2\).*\(240, 6, 20, 3\)"):
        catf.offroad_rate(demo_index, np.zeros((240, 6, 20, 3)), confidences)
    with pytest.raises(ValueError, match=r"\(N, K, T, 2\)"):
        catf.offroad_rate(demo_index, trajectories[0], confidences)
    with pytest.raises(ValueError, match=r"confidences must have shape \(N, K\) = \(240, 6\)"):
        catf.offroad_rate(demo_index, trajectories, confidences[:, :5])
    bad = trajectories.copy()
    bad[7, 2, 3, 1] = np.nan
    with pytest.raises(ValueError, match=r"trajectories\[7, 2, 3, 1\] is nan"):
        catf.offroad_rate(demo_index, bad, confidences)
    negative = confidences.copy()
    negative[3, 1] = -0.5
    with pytest.raises(ValueError, match=r"confidences\[3, 1\] is negative"):
        catf.offroad_rate(demo_index, trajectories, negative)
    with pytest.raises(ValueError, match="k must be"):
        catf.offroad_rate(demo_index, trajectories, confidences, k=0)
    with pytest.raises(ValueError, match="unmapped"):
        catf.offroad_rate(demo_index, trajectories, confidences, unmapped="ignore")
    with pytest.raises(TypeError):
        catf.offroad_rate(demo_index, trajectories.astype(str), confidences)


def test_no_hypotheses_or_no_steps_are_refused(demo_index):
    for shape in [(2, 0, 5, 2), (2, 3, 0, 2)]:
        with pytest.raises(ValueError, match=r"at least one hypothesis \(K\) and one step \(T\)"):
            catf.offroad_rate(demo_index, np.zeros(shape), np.ones(shape[:2]))


def test_no_agents(demo_index):
    r = catf.offroad_rate(demo_index, np.zeros((0, 6, 50, 2)), np.zeros((0, 6)))
    assert r["agents"] == 0 and r["offroad_rate"] == 0.0 and r["waypoints"] == 0


def test_big_predictions_against_numpy(demo_index, demo_map):
    trajectories, confidences = random_predictions(demo_map.extent, 10_000, 6, 50, seed=9)  # 3 M waypoints
    for k in (1, 3):
        r = catf.offroad_rate(demo_index, trajectories, confidences, k=k, threads=2)
        top = np.argsort(-confidences, axis=1, kind="stable")[:, :k]  # ties keep the order given
        counted = np.take_along_axis(trajectories, top[:, :, None, None], axis=1)
        off = ~demo_index.drivable(counted)
        assert r["waypoints"] == off.size and r["offroad_waypoints"] == off.sum()
        assert r["offroad_rate"] == off.sum() / off.size


def test_real_map_equals_the_cli(tmp_path):
    osm = shared("interaction/DR_USA_Intersection_EP0.osm")
    index = catf.GridIndex.build(catf.load_map(str(osm)))
    trajectories, confidences = random_predictions(index.extent, 60, 6, 30, seed=4)
    path = tmp_path / "pred.csv"
    write_long_csv(path, trajectories, confidences)
    for unmapped in ("count", "exclude"):
        py = catf.offroad_rate(index, trajectories, confidences, k=3, unmapped=unmapped)
        compare_with_cli(py, catf_json("offroad-rate", "--map", osm, "--pred", path, "--unmapped", unmapped))
