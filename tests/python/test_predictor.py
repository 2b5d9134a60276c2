"""catf.Predictor: the bundled model predicts what `catf predict` writes, and its output feeds
offroad_rate and filter as the CLI's does."""

import os
import subprocess
import sys

import numpy as np
import pytest

import catf
from conftest import catf_json, read_long_csv, shared

FRAME = 60


@pytest.fixture(scope="module")
def model():
    catf.set_threads(1)  # as the catf commands below run (--threads 1): the same results to the bit
    return catf.Predictor.load()


def test_import_catf_does_not_load_libtorch():
    code = "import sys, catf; catf.GridIndex; assert 'catf._predictor' not in sys.modules; catf.Predictor"
    subprocess.run([sys.executable, "-c", code], check=True)


def test_default_model(model):
    assert model.kind == "catf" and model.hypotheses == 6 and model.future == 50 and model.history == 10
    assert model.path.endswith("catf_cpu.catf") and model.parameters > 0 and model.dt == pytest.approx(0.1)


def test_predict_equals_catf_predict(model, town, tmp_path):
    map_path, tracks_path = town
    m = catf.load_map(str(map_path))
    forecast = model.predict(m, catf.read_tracks(str(tracks_path)), FRAME)
    out = tmp_path / "pred.csv"
    cli = catf_json("predict", "--map", map_path, "--tracks", tracks_path, "--frame", FRAME, "--out", out, "--threads", 1)
    written = read_long_csv(out)
    n = len(forecast.agent_ids)
    assert n == cli["agents"] > 0 and forecast.trajectories.shape == (n, 6, 50, 2)
    assert forecast.confidences.shape == (n, 6) and (forecast.frame_ids == FRAME).all()
    for i, agent in enumerate(forecast.agent_ids):  # exactly: one model, one thread, round-trip CSV
        for mode, conf, waypoints in written[agent]:
            assert conf == forecast.confidences[i, mode]
            assert np.array_equal(waypoints, forecast.trajectories[i, mode])
    # Its off-road rate is the CLI's.
    index = catf.GridIndex.build(m)
    assert catf.offroad_rate(index, forecast.trajectories, forecast.confidences, k=3)["offroad_rate"] == cli["offroad_rate_3"]


def test_predict_on_an_index_and_one_scene(model, town):
    map_path, tracks_path = town
    tracks = catf.read_tracks(str(tracks_path))
    index = catf.GridIndex.build(catf.load_map(str(map_path)))
    forecast = model.predict(index, tracks, FRAME, scene=tracks.scenes[0]["scene_id"])
    assert forecast.trajectories.shape[1:] == (6, 50, 2)
    filtered = catf.filter(index, forecast.trajectories, forecast.confidences)
    assert filtered.confidences.shape == forecast.confidences.shape


def test_without_a_frame_each_scene_at_its_busiest(model, town, tmp_path):
    map_path, tracks_path = town
    forecast = model.predict(catf.load_map(str(map_path)), catf.read_tracks(str(tracks_path)))
    out = tmp_path / "pred.csv"
    cli = catf_json("predict", "--map", map_path, "--tracks", tracks_path, "--out", out, "--threads", 1)
    written = read_long_csv(out)
    assert len(forecast.agent_ids) == cli["agents"] > 0 and set(forecast.agent_ids) == set(written)
    assert list(np.unique(forecast.frame_ids)) == cli["frames"]
    for i, agent in enumerate(forecast.agent_ids):
        assert np.array_equal(written[agent][0][2], forecast.trajectories[i, written[agent][0][0]])


def test_constant_velocity(town):
    map_path, tracks_path = town
    cv = catf.Predictor.constant_velocity()
    forecast = cv.predict(catf.load_map(str(map_path)), catf.read_tracks(str(tracks_path)), FRAME)
    assert cv.hypotheses == 1 and forecast.trajectories.shape[1:] == (1, 50, 2)
    assert (forecast.confidences == 1.0).all()


def test_errors(model, town, tmp_path):
    map_path, tracks_path = town
    m, tracks = catf.load_map(str(map_path)), catf.read_tracks(str(tracks_path))
    with pytest.raises(catf.PredictorError, match="no agent has 10 frames of history at frame 5000"):
        model.predict(m, tracks, 5000)
    with pytest.raises(catf.PredictorError, match="no scene 'elsewhere'"):
        model.predict(m, tracks, FRAME, scene="elsewhere")
    with pytest.raises(TypeError, match="catf.Map or a catf.GridIndex"):
        model.predict("map.osm", tracks, FRAME)
    with pytest.raises(TypeError, match="index must be a catf.GridIndex"):
        model.predict(m, tracks, FRAME, index="index.catfidx")
    with pytest.raises(TypeError, match="Predictor.load"):
        catf.Predictor.__new__(catf.Predictor)
    with pytest.raises(ValueError, match="null byte"):
        catf.Predictor.load(str(tmp_path / "model\0.catf"))
    with pytest.raises(catf.PredictorError, match="nowhere.catf"):
        catf.Predictor.load(str(tmp_path / "nowhere.catf"))
    junk = tmp_path / "junk.catf"
    junk.write_bytes(b"not a model")
    with pytest.raises(catf.Error, match="junk.catf"):
        catf.Predictor.load(str(junk))


def test_shared_interaction_recording(model):
    osm = shared("interaction/DR_USA_Intersection_EP0.osm")
    tracks = catf.read_tracks(str(shared("interaction/vehicle_tracks_000.csv")))
    forecast = model.predict(catf.load_map(str(osm)), tracks, 100)
    assert len(forecast.agent_ids) > 0 and np.isfinite(forecast.trajectories).all()


def test_a_session_predicts_what_predict_does_call_after_call(model, town):
    map_path, tracks_path = town
    m = catf.load_map(str(map_path))
    tracks = catf.read_tracks(str(tracks_path))
    expected = model.predict(m, tracks, FRAME)
    session = model.session(m)  # its own index, built once
    del m  # the session keeps the map alive
    for frame in (FRAME, FRAME + 5, FRAME):  # reused buffers: another frame in between changes nothing
        got = session.predict(tracks, frame)
        if frame != FRAME:
            assert (got.frame_ids == frame).all()
            continue
        assert got.agent_ids == expected.agent_ids
        assert np.array_equal(got.trajectories, expected.trajectories)
        assert np.array_equal(got.confidences, expected.confidences)
    index = catf.GridIndex.build(catf.load_map(str(map_path)))
    on_index = model.session(index).predict(tracks, FRAME, scene=tracks.scenes[0]["scene_id"])
    assert np.array_equal(on_index.trajectories, model.predict(index, tracks, FRAME, scene=tracks.scenes[0]["scene_id"]).trajectories)
    with pytest.raises(TypeError, match="Predictor.session"):
        type(session)()
    with pytest.raises(ValueError, match="index= only with a catf.Map"):
        model.session(index, index=index)
    with pytest.raises(catf.PredictorError, match="no scene 'nope'"):
        session.predict(tracks, FRAME, scene="nope")


def test_a_session_recalibrates_its_confidences_from_the_outcomes_it_has_seen(model, town):
    """Once a forecast's 5 s have passed, the session learns whether its top hypothesis was the
    closest and shifts later forecasts' top confidence; trajectories and ranking stay predict's."""
    map_path, tracks_path = town
    m = catf.load_map(str(map_path))
    tracks = catf.read_tracks(str(tracks_path))
    session, fixed = model.session(m), model.session(m, confidence_adapt=0)
    learnt = []
    for frame in range(20, 200, 10):
        expected = model.predict(m, tracks, frame)
        got, same = session.predict(tracks, frame), fixed.predict(tracks, frame)
        assert np.array_equal(got.trajectories, expected.trajectories)
        assert np.array_equal(same.confidences, expected.confidences) and fixed.outcomes == 0
        assert (got.confidences.argmax(1) == expected.confidences.argmax(1)).all()
        assert np.allclose(got.confidences.sum(1), 1.0)
        if frame < 20 + 50:  # nothing has resolved yet
            assert session.outcomes == 0 and np.array_equal(got.confidences, expected.confidences)
        learnt.append(session.outcomes)
    assert learnt[-1] > 0 and learnt == sorted(learnt)
    assert not np.array_equal(got.confidences, expected.confidences)
    with pytest.raises(ValueError, match="confidence_adapt"):
        model.session(m, confidence_adapt=-1)


def test_the_allocator_is_tuned_as_the_commands_tune_it():
    code = "import catf; catf.Predictor; print(catf.allocator_tuned())"
    tuned = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True).stdout
    assert tuned.strip() == "True"
    env = dict(os.environ, CATF_TUNE_ALLOCATOR="0")
    untuned = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True, env=env).stdout
    assert untuned.strip() == "False"


def test_predict_remembers_only_the_map_it_was_last_given(model, town, demo_map):
    map_path, tracks_path = town
    tracks = catf.read_tracks(str(tracks_path))
    m = catf.load_map(str(map_path))
    first = model.predict(m, tracks, FRAME)
    # Another map: its own raster, not the remembered one (the demo town is another road network).
    other = model.predict(demo_map, tracks, FRAME)
    assert np.array_equal(other.trajectories, model.session(demo_map).predict(tracks, FRAME).trajectories)
    assert not np.array_equal(other.trajectories, first.trajectories)
    # A map that died and another at what may be its address: never mistaken for it.
    del m
    again = model.predict(catf.load_map(str(map_path)), tracks, FRAME)
    assert np.array_equal(again.trajectories, first.trajectories)
    assert not np.array_equal(model.predict(demo_map, tracks, FRAME).trajectories, first.trajectories)


def test_feasibility_of_a_forecast_is_the_clis(model, town, tmp_path):
    map_path, tracks_path = town
    m = catf.load_map(str(map_path))
    index = catf.GridIndex.build(m)
    tracks = catf.read_tracks(str(tracks_path))
    f = model.predict(m, tracks, FRAME, index=index)
    r = catf.feasibility(index, f.trajectories, f.confidences, tracks=tracks, agent_ids=f.agent_ids,
                         scene_ids=f.scene_ids, frame=FRAME)
    out = tmp_path / "pred.csv"
    catf_json("predict", "--map", map_path, "--tracks", tracks_path, "--frame", FRAME, "--out", out, "--threads", 1)
    cli = catf_json("feasibility", "--map", map_path, "--pred", out, "--tracks", tracks_path, "--frame", FRAME, "--json")
    assert r["agents"] == cli["agents"] == len(f.agent_ids) and r["agents_with_track"] == r["agents"]
    for key in ("offroad_rate_1", "kinematic_rate_3", "collision_rate_6", "stationary_agents", "offroad_waypoints"):
        assert r[key] == pytest.approx(cli[key], abs=1e-12), key
    # Without the queue rule a stopped car's queue counts too: the same as the CLI's, never fewer.
    no_queue = catf.feasibility(index, f.trajectories, f.confidences, tracks=tracks, agent_ids=f.agent_ids,
                                scene_ids=f.scene_ids, frame=FRAME, queue_lateral=0.0)
    cli0 = catf_json("feasibility", "--map", map_path, "--pred", out, "--tracks", tracks_path, "--frame", FRAME,
                     "--queue-lateral", "0", "--json")
    assert no_queue["collision_rate_6"] == pytest.approx(cli0["collision_rate_6"], abs=1e-12)
    assert no_queue["collision_rate_6"] >= r["collision_rate_6"]
    with pytest.raises(ValueError, match="queue_lateral"):
        catf.feasibility(index, f.trajectories, f.confidences, queue_lateral=-1.0)
    # Limits by class, and the errors.
    strict = catf.feasibility(index, f.trajectories, f.confidences, tracks=tracks, agent_ids=f.agent_ids,
                              scene_ids=f.scene_ids, frame=FRAME,
                              limits={c: {"max_speed": 0.01} for c in ("car", "truck", "motorcycle")})
    first = f.trajectories[:, 0]  # each agent's most confident hypothesis
    moving = np.hypot(*(first[:, -1] - first[:, 0]).T) > 1.0  # so faster than 0.01 m/s somewhere
    assert strict["kinematic_rate_1"] >= moving.mean() > 0
    with pytest.raises(ValueError, match="positive"):
        catf.feasibility(index, f.trajectories, f.confidences, limits={"car": {"max_speed": -1}})
    with pytest.raises(ValueError, match="agent_ids"):
        catf.feasibility(index, f.trajectories, f.confidences, tracks=tracks)


def test_evaluate_is_catf_eval(model, town, tmp_path):
    """Predictor.evaluate runs catf eval's evaluation: the same keys and, on one thread, the same
    values, with and without the filter."""
    map_path, tracks_path = town
    manifest = tmp_path / "town.txt"
    manifest.write_text(f"{map_path} {tracks_path} stride=5\n")
    for flags, kwargs in (((), {}), (("--filter", "--lambda", "5"), {"filter": True, "lam": 5.0}),
                          (("--filter", "--snap", "0"), {"filter": True, "snap": 0.0}),
                          (("--confidence-adapt", "0"), {"confidence_adapt": 0.0})):
        cli = catf_json("eval", "--data", manifest, "--split", "all", "--no-cache", "--threads", 1, *flags)
        ours = model.evaluate(str(manifest), split="all", cache="", **kwargs)
        assert set(ours) == set(cli) and ours["samples"] > 0
        assert ours["filter"] == ("--filter" in flags) and ours["split"] == "all" and ours["model"].endswith("catf_cpu.catf")
        for key in cli:
            if key not in ("predict_s", "model"):
                assert ours[key] == cli[key], key
    assert model.evaluate([str(manifest)], split="all", cache="", max_samples=3)["samples"] == 3


def test_evaluate_errors(model, tmp_path):
    with pytest.raises(ValueError, match="split must be"):
        model.evaluate("x.txt", split="dev")
    with pytest.raises(ValueError, match="snap"):
        model.evaluate("x.txt", filter=True, snap=-1.0)
    with pytest.raises(ValueError, match="confidence_adapt"):
        model.evaluate("x.txt", confidence_adapt=-1.0)
    with pytest.raises(TypeError, match="manifest"):
        model.evaluate([1])
    with pytest.raises(catf.Error, match="nowhere.txt"):
        model.evaluate(str(tmp_path / "nowhere.txt"))
