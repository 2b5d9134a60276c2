"""scripts/filter_demoted.py on a crafted location: a straight road, one car whose first
hypothesis (the right distance, but drifting off the road's side late) the filter swaps for a
short one that stays on the road."""
import json
import os
import subprocess
import sys

SCRIPT = os.path.join(os.environ.get("CATF_SOURCE_DIR", "."), "scripts", "filter_demoted.py")


def square(x0, y0, x1, y1):
    return {"type": "Feature", "properties": {},
            "geometry": {"type": "Polygon", "coordinates": [[[x0, y0], [x1, y0], [x1, y1], [x0, y1], [x0, y0]]]}}


def write_predictions(path, modes):
    with open(path, "w") as f:
        f.write("scene_id,agent_id,mode,confidence,step,x,y\n")
        for mode, (confidence, points) in enumerate(modes):
            for step, (x, y) in enumerate(points, 1):
                f.write(f"r@1,7,{mode},{confidence},{step},{x},{y}\n")


def test_the_demoted_hypothesis_was_closer_and_longer(tmp_path):
    # The road y in [-5, 5]; a second road far up makes the map's extent cover y = 8.
    with open(tmp_path / "map.geojson", "w") as f:
        json.dump({"type": "FeatureCollection", "features": [square(0, -5, 100, 5), square(0, 20, 100, 30)]}, f)
    with open(tmp_path / "truth.csv", "w") as f:
        f.write("scene_id,agent_id,step,x,y,avail\n")
        for s in range(1, 31):
            f.write(f"r@1,7,{s},{s},0,1\n")
    long_ = [(s, 0 if s <= 25 else 8) for s in range(1, 31)]  # off the road from step 26
    short = [(s / 3, 0) for s in range(1, 31)]
    write_predictions(tmp_path / "nofilter.csv", [(0.7, long_), (0.3, short)])
    write_predictions(tmp_path / "filter.csv", [(0.2, long_), (0.8, short)])
    out = subprocess.run([sys.executable, SCRIPT, str(tmp_path / "map.geojson"), str(tmp_path / "nofilter.csv"),
                          str(tmp_path / "filter.csv"), str(tmp_path / "truth.csv")],
                         check=True, capture_output=True, text=True).stdout
    r = json.loads(out)
    assert r["changed"] == 1 and r["demoted_was_closer"] == 1.0
    assert r["demoted_offroad_waypoints"] == 5 and r["demoted_first_offroad_step_median"] == 26
    assert r["demoted_offroad_beyond_extent"] == 0.0 and r["truth_offroad_share"] == 0.0
    assert r["travel_median_m"]["truth"] == 29.0 and r["travel_median_m"]["promoted"] == round(29 / 3, 2)
