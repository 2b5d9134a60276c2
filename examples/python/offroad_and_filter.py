"""Off-road rate and filter of predictions held in numpy (the Python side of `catf offroad-rate`
and `catf filter`), no files in between.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/offroad_and_filter.py
    ... offroad_and_filter.py --map map.osm --pred predictions.npz --out filtered.npz

predictions.npz holds `trajectories` (N, K, T, 2, map-frame metres) and `confidences` (N, K), as
a model's output would be saved with np.savez. Without --pred, hypotheses are made up on the
map: straight lines from drivable points in random directions, so that some leave the road.
"""

import argparse
from pathlib import Path

import numpy as np

import catf

DEMO_MAP = Path(__file__).resolve().parents[2] / "data" / "maps" / "demo_town.geojson"


def made_up_predictions(index, agents=2000, hypotheses=6, steps=50, seed=1):
    """Hypotheses from drivable start points: straight lines at 2-15 m/s, 10 Hz, a few degrees
    off one of the four axis directions that is still drivable 15 m ahead."""
    rng = np.random.default_rng(seed)
    min_x, min_y, max_x, max_y = index.extent
    candidates = rng.uniform([min_x, min_y], [max_x, max_y], size=(20 * agents, 2))
    start = candidates[index.drivable(candidates)][:agents]  # drivable points only
    axes = np.array([[1, 0], [0, 1], [-1, 0], [0, -1]])
    ahead = index.drivable(start[:, None, :] + 15.0 * axes)  # (N, 4): one batch query
    pick = np.argmax(ahead * rng.uniform(0.1, 1.0, size=ahead.shape), axis=1)  # a random drivable one
    heading = pick[:, None] * np.pi / 2 + rng.normal(0.0, 0.08, size=(len(start), hypotheses))
    speed = rng.uniform(2.0, 15.0, size=(len(start), hypotheses))
    t = 0.1 * np.arange(1, steps + 1)
    direction = np.stack([np.cos(heading), np.sin(heading)], axis=-1)  # (N, K, 2)
    trajectories = start[:, None, None, :] + (speed[..., None, None] * t[:, None]) * direction[:, :, None, :]
    confidences = rng.dirichlet(np.ones(hypotheses), size=len(start))
    return trajectories, confidences


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--map", default=str(DEMO_MAP), help="a map (Lanelet2, Argoverse 2, CommonRoad, GeoJSON)")
    parser.add_argument("--pred", help="an .npz with trajectories (N, K, T, 2) and confidences (N, K)")
    parser.add_argument("--out", help="write the filtered confidences and order here (.npz)")
    parser.add_argument("--lam", type=float, default=10.0, help="the filter's lambda (default 10)")
    args = parser.parse_args()

    index = catf.GridIndex.build(catf.load_map(args.map))
    if args.pred:
        data = np.load(args.pred)
        trajectories, confidences = data["trajectories"], data["confidences"]
    else:
        trajectories, confidences = made_up_predictions(index)
    n, k, t, _ = trajectories.shape
    print(f"{n} agents, {k} hypotheses of {t} steps on {args.map}")

    for K in (1, 3, 6):  # eq. 12, exactly as `catf offroad-rate --k K --json` answers
        r = catf.offroad_rate(index, trajectories, confidences, k=K)
        print(f"r_o,{K} = {r['offroad_rate']:.4f}  ({r['offroad_waypoints']} of {r['waypoints']} waypoints; "
              f"{r['outside_map_rate']:.2%} outside the map's extent; {r['query_ms']:.1f} ms)")

    filtered = catf.filter(index, trajectories, confidences, lam=args.lam)
    print(f"filter (lambda {args.lam}): {filtered.report['infeasible_hypotheses']} of "
          f"{filtered.report['hypotheses_in']} hypotheses leave the road, "
          f"{filtered.report['agents_reordered']} agents get a new most confident one")
    for K in (1, 3):  # the same trajectories, the new confidences
        r = catf.offroad_rate(index, trajectories, filtered.confidences, k=K)
        print(f"r_o,{K} after the filter = {r['offroad_rate']:.4f}")

    # The worst agents: the most off-road waypoints among their 3 most confident hypotheses.
    per_agent = catf.offroad_rate(index, trajectories, confidences, k=3, per_agent=True)["per_agent"]
    worst = np.argsort(-per_agent["offroad_rate"], kind="stable")[:3]
    print("most off-road agents (r_o,3):", ", ".join(f"{a} ({per_agent['offroad_rate'][a]:.2f})" for a in worst))

    if args.out:
        np.savez(args.out, confidences=filtered.confidences, order=filtered.order)
        print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
