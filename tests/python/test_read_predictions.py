"""catf.read_predictions: the long CSV and an INTERACTION benchmark submission as arrays, equal to
what catf offroad-rate reads from the same files; shapes that do not make one array are refused."""

import numpy as np
import pytest

import catf
from conftest import DEMO_MAP, catf_json, random_predictions, write_long_csv


def test_long_csv_round_trips_and_matches_the_cli(demo_map, demo_index, tmp_path):
    trajectories, confidences = random_predictions(demo_map.extent, 5, 3, 7, seed=4)
    path = tmp_path / "pred.csv"
    write_long_csv(path, trajectories, confidences)
    p = catf.read_predictions(str(path))
    assert p["format"] == "long" and not p["ranked_only"]
    np.testing.assert_allclose(p["trajectories"], trajectories, rtol=0, atol=1e-12)
    np.testing.assert_allclose(p["confidences"], confidences, rtol=0, atol=1e-12)
    assert len(p["scene_id"]) == len(p["agent_id"]) == 5
    py = catf.offroad_rate(demo_index, p["trajectories"], p["confidences"], k=2)
    cli = catf_json("offroad-rate", "--map", DEMO_MAP, "--pred", path, "--k", 2)
    assert py["offroad_rate"] == cli["offroad_rate"]


def test_a_benchmark_submission_is_ranked(tmp_path):
    path = tmp_path / "DR_CHN_Merging_ZS0_sub.csv"
    path.write_text(
        "case_id,track_id,frame_id,timestamp_ms,agent_type,track_to_predict,x1,y1,x2,y2\n"
        "1.0,7,12,1200,car,1,2,0,3,0\n"
        "1.0,7,11,1100,car,1,1,0,1.5,0\n"
    )
    p = catf.read_predictions(str(path))
    assert p["format"] == "interpret" and p["ranked_only"]
    assert p["scene_id"] == ["DR_CHN_Merging_ZS0_case1"] and p["agent_id"] == ["7"]
    assert p["trajectories"].shape == (1, 2, 2, 2)
    np.testing.assert_array_equal(p["trajectories"][0, 1, :, 0], [1.5, 3.0])  # modality 2, frames 11, 12
    np.testing.assert_allclose(p["confidences"][0], [2 / 3, 1 / 3])


def test_ragged_files_and_bad_files_are_refused(tmp_path):
    ragged = tmp_path / "ragged.csv"
    ragged.write_text("scene_id,agent_id,mode,confidence,step,x,y\ns,a,0,1,1,0,0\ns,b,0,1,1,0,0\ns,b,0,1,2,0,0\n")
    with pytest.raises(ValueError, match="different numbers of hypotheses or steps"):
        catf.read_predictions(str(ragged))
    bad = tmp_path / "bad.csv"
    bad.write_text("scene_id,agent_id,mode,confidence,step,x,y\ns,a,0,1,1,nan,0\n")
    with pytest.raises(catf.Error, match="bad.csv"):
        catf.read_predictions(str(bad))
