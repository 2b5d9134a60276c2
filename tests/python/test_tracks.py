"""catf.read_tracks: one numpy array per field, the file's values; the three formats."""

import numpy as np
import pytest

import catf
from conftest import shared

FIELDS = ("x", "y", "heading", "vx", "vy", "length", "width", "frame_id", "scene", "track", "type")


def check_consistent(tracks):
    n = len(tracks)
    for name in FIELDS:
        assert tracks[name].shape == (n,) and np.array_equal(getattr(tracks, name), tracks.fields[name])
    assert tracks.track.max() < len(tracks.track_ids) and tracks.scene.max() < len(tracks.scenes)
    assert tracks.type.max() < len(tracks.type_names)
    assert np.array_equal(tracks.track_scene[tracks.track], tracks.scene)
    assert not tracks.x.flags.writeable  # what predict reads is the C++ copy: no edits that would not count


def test_interaction_csv_values(town):
    _, path = town
    tracks = catf.read_tracks(str(path))
    check_consistent(tracks)
    csv = np.genfromtxt(path, delimiter=",", names=True, dtype=None, encoding=None)
    order = np.lexsort((csv["frame_id"], csv["track_id"]))
    csv = csv[order]
    assert len(tracks) == len(csv) and tracks.scenes[0]["format"] == "interaction"
    for ours, theirs in (("x", "x"), ("y", "y"), ("vx", "vx"), ("vy", "vy"), ("heading", "psi_rad"),
                         ("length", "length"), ("width", "width"), ("frame_id", "frame_id")):
        assert np.array_equal(tracks[ours], csv[theirs]), ours
    ids = np.array(tracks.track_ids)[tracks.track]
    assert np.array_equal(ids.astype(int), csv["track_id"])
    assert np.array_equal(np.array(tracks.type_names)[tracks.type], csv["agent_type"])
    assert tracks.x.dtype == np.float64 and tracks.frame_id.dtype == np.int64


def test_errors(tmp_path):
    with pytest.raises(catf.Error, match="nowhere.csv"):
        catf.read_tracks(str(tmp_path / "nowhere.csv"))
    bad = tmp_path / "bad.csv"
    bad.write_text("track_id,frame_id,x,y\n1,1,abc,2\n")
    with pytest.raises(catf.Error, match="bad.csv"):
        catf.read_tracks(str(bad))
    with pytest.raises(catf.DataError, match="parquet"):
        catf.read_tracks(str(bad), format="parquet")
    small = tmp_path / "ok.csv"
    small.write_text("track_id,frame_id,x,y\n1,1,0,0\n1,2,1,0\n2,1,5,5\n")
    tracks = catf.read_tracks(str(small))
    assert len(tracks) == 3 and tracks.track_ids == ["1", "2"]
    with pytest.raises(KeyError):
        tracks["speed"]
    with pytest.raises(ValueError, match="null byte"):  # would read ok.csv
        catf.read_tracks(str(small) + "\0.gz")
    with pytest.raises(TypeError, match="read_tracks"):
        catf.Tracks.__new__(catf.Tracks)


def test_shared_interaction():
    tracks = catf.read_tracks(str(shared("interaction/vehicle_tracks_000.csv")))
    check_consistent(tracks)
    assert len(tracks) == 14_118 and len(tracks.track_ids) == 74  # as ../shared/data/README.md says


def test_shared_commonroad():
    tracks = catf.read_tracks(str(shared("commonroad/USA_US101-4_1_T-1.xml")))
    check_consistent(tracks)
    assert tracks.scenes[0]["format"] == "commonroad" and len(tracks.track_ids) == 22
    assert abs(tracks.scenes[0]["dt"] - 0.1) < 1e-12


def test_shared_l5kit_zarr():
    path = shared("l5kit/single_scene.zarr")
    tracks = catf.read_tracks(str(path))
    check_consistent(tracks)
    assert tracks.scenes[0]["format"] == "l5kit" and len(tracks) == 20_802
    with_ego = catf.read_tracks(str(path), l5kit_ego=True)
    assert "ego" in with_ego.track_ids and len(with_ego) > len(tracks)
