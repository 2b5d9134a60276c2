"""python_bench: catf.GridIndex.drivable from Python against the raw C++ batch call on the same
arrays, and catf.offroad_rate's wall time against its library call, in one run.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_bench.py [--points N] [--quick]

For each map (the bundled demo town; the shared INTERACTION EP0 map when ../shared/data is
there) it draws N uniform points over the map's extent (padded by 5 %) as one (N, 2) float64
array, then times, best of --repeats after a warm-up: GridIndex.drivable(xy) (the binding: array
checks, the output array, the GIL released, the non-finite check) and catf._bench.time_drivable, the
C++ GridIndex::drivable batch on the same buffer with no Python in between; the same for two
1-D arrays and for 2 threads. offroad_rate runs on 20,000 agents x 6 x 50 steps. One JSON line on
stdout. Exits 1 if the answers of the forms and thread counts disagree (not on speed).
"""

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

import catf
from catf import _bench

ROOT = Path(__file__).resolve().parents[1]
MAPS = [("demo_town", ROOT / "data" / "maps" / "demo_town.geojson"),
        ("DR_USA_Intersection_EP0", ROOT.parent / "shared" / "data" / "interaction" / "DR_USA_Intersection_EP0.osm")]


def best_time(f, repeats):
    f()  # warm-up: page faults, caches
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - start)
    return best


def uniform_points(extent, n, seed=1):
    min_x, min_y, max_x, max_y = extent
    pad_x, pad_y = 0.05 * (max_x - min_x), 0.05 * (max_y - min_y)
    rng = np.random.default_rng(seed)
    return rng.uniform([min_x - pad_x, min_y - pad_y], [max_x + pad_x, max_y + pad_y], size=(n, 2))


def bench_drivable(index, n, repeats):
    xy = uniform_points(index.extent, n)
    x, y = xy[:, 0].copy(), xy[:, 1].copy()
    answer = index.drivable(xy)
    agree = (np.array_equal(index.drivable(x, y), answer) and np.array_equal(index.drivable(xy, threads=2), answer))
    rate = lambda seconds: round(n / seconds / 1e6, 1)  # noqa: E731 (M points/s)
    py1 = best_time(lambda: index.drivable(xy), repeats)
    cpp1 = min(_bench.time_drivable(index, xy, 1, repeats) for _ in range(2))
    py_xy = best_time(lambda: index.drivable(x, y), repeats)
    py2 = best_time(lambda: index.drivable(xy, threads=2), repeats)
    cpp2 = _bench.time_drivable(index, xy, 2, repeats)
    return agree, {
        "points": n, "drivable_fraction": round(float(answer.mean()), 4),
        "python_mpts_s": rate(py1), "cpp_batch_mpts_s": rate(cpp1), "python_over_cpp": round(py1 / cpp1, 3),
        "python_x_y_mpts_s": rate(py_xy), "python_2_threads_mpts_s": rate(py2), "cpp_2_threads_mpts_s": rate(cpp2),
    }


def bench_offroad(index, agents, repeats):
    rng = np.random.default_rng(2)
    start = uniform_points(index.extent, agents)[:, None, None, :]
    trajectories = start + np.cumsum(rng.normal(0, 1.0, size=(agents, 6, 50, 2)), axis=2)
    confidences = rng.dirichlet(np.ones(6), size=agents)
    results = []
    wall = best_time(lambda: results.append(catf.offroad_rate(index, trajectories, confidences, k=6)), repeats)
    library_ms = min(r["query_ms"] for r in results)
    waypoints = trajectories.size // 2
    return {"agents": agents, "waypoints": waypoints, "k": 6, "wall_ms": round(1e3 * wall, 2),
            "library_ms": round(library_ms, 2), "mwaypoints_s": round(waypoints / wall / 1e6, 1)}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--points", type=int, default=4 << 20, help="points per map (default 4 M)")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--quick", action="store_true", help="a smoke run: 100 k points, 2,000 agents")
    args = parser.parse_args()
    n, agents, repeats = (100_000, 2_000, 2) if args.quick else (args.points, 20_000, args.repeats)

    ok, maps = True, []
    for name, path in MAPS:
        if not path.exists():
            print(f"python_bench: {path} absent, skipped", file=sys.stderr)
            continue
        index = catf.GridIndex.build(catf.load_map(str(path)))
        agree, drivable = bench_drivable(index, n, repeats)
        ok &= agree
        maps.append({"map": name, "cells": index.stats["cells"], "edges": index.stats["edges"], **drivable,
                     "offroad_rate": bench_offroad(index, agents, repeats), "agree": agree})
        print(f"python_bench: {name}: {drivable['python_mpts_s']} M points/s from Python, "
              f"{drivable['cpp_batch_mpts_s']} M/s the C++ batch", file=sys.stderr)
    print(json.dumps({"bench": "python", "python": platform.python_version(), "numpy": np.__version__,
                      "cpu": platform.processor() or platform.machine(), "cores": os.cpu_count(),
                      "load_average": [round(v, 2) for v in os.getloadavg()], "maps": maps}))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
