"""python_latency: catf.Predictor.predict's latency from Python against the C++ library's, same run.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_latency.py [--calls 200] [--warmup 20]
        [--threads 1,2] [--model PATH] [--latency-bench build/bin/latency_bench]

Runs build/bin/latency_bench first (the C++ reference: its scenes, a roundabout of 21 agents and a
crowded scene of 100, written as tracks files for this script), then times one call per tick
for the same scenes and thread counts, 200 calls after a warm-up: features from the tracks, the
network, the numpy result; mode "predict" is Predictor.predict(map, tracks, frame, index=index),
mode "session" a Predictor.session(map, index=index)'s predict(tracks, frame). One JSON line per
scene, thread count and mode (p50, p90, p99, max in ms, page faults per call) and one comparing
it with the C++ line of the same scene and thread count: `p50_vs_cpp` (target <= 1.2 for the
roundabout on 1 thread) and `p99_vs_p50` (target <= 2). Exits 1 if a scene's agent count differs
from the C++ run's, and with latency_bench's status if it fails (77: no shared data, skipped).
"""

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def percentiles(ms):
    """Nearest rank, as bench/support/latency.h."""
    v = sorted(ms)

    def rank(q):
        r = -(-q * len(v) // 1)  # ceil
        return v[min(len(v), max(int(r), 1)) - 1]

    return {"p50_ms": rank(0.50), "p90_ms": rank(0.90), "p99_ms": rank(0.99), "max_ms": v[-1]}


def page_faults():
    u = resource.getrusage(resource.RUSAGE_SELF)
    return u.ru_minflt + u.ru_majflt


def cpp_reference(args, scene_dir):
    cmd = [args.latency_bench, "--calls", str(args.calls), "--warmup", str(args.warmup),
           "--threads", args.threads, "--write-scenes", scene_dir]
    if args.model:
        cmd += ["--model", args.model]
    run = subprocess.run(cmd, capture_output=True, text=True)
    if run.returncode != 0:
        sys.stderr.write(run.stderr)
        sys.exit(run.returncode)  # 77: the shared data is not there (skipped)
    out = run.stdout
    lines = [json.loads(line) for line in out.splitlines() if line.strip()]
    return {(r["scene"], r["threads"]): r for r in lines if r["bench"] == "latency"}


def time_calls(call, args):
    for _ in range(args.warmup):
        agents = len(call().agent_ids)
    ms = []
    faults = page_faults()
    for _ in range(args.calls):
        start = time.perf_counter()
        call()
        ms.append((time.perf_counter() - start) * 1e3)
    line = {"agents": agents, "calls": args.calls, "warmup": args.warmup}
    line.update({k: round(v, 3) for k, v in percentiles(ms).items()})
    line["page_faults_per_call"] = round((page_faults() - faults) / args.calls, 1)
    return line


def time_scene(catf, model, map_path, tracks_path, frame, args):
    """{mode: line} for Predictor.predict with a built index and for a session's predict."""
    m = catf.load_map(map_path)
    index = catf.GridIndex.build(m)
    tracks = catf.read_tracks(tracks_path)
    session = model.session(m, index=index)
    return {"predict": time_calls(lambda: model.predict(m, tracks, frame, index=index), args),
            "session": time_calls(lambda: session.predict(tracks, frame), args)}


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--calls", type=int, default=200)
    p.add_argument("--warmup", type=int, default=20)
    p.add_argument("--threads", default="1,2")
    p.add_argument("--model", default=None, help="a model file (default: the bundled catf_cpu)")
    p.add_argument("--latency-bench", default=str(ROOT / "build" / "bin" / "latency_bench"))
    args = p.parse_args()
    import catf

    model = catf.Predictor.load(args.model)
    ok = True
    with tempfile.TemporaryDirectory(prefix="catf_latency_") as scene_dir:
        cpp = cpp_reference(args, scene_dir)
        scenes = [line.split() for line in (Path(scene_dir) / "scenes.txt").read_text().splitlines()]
        for name, map_path, tracks_path, frame in scenes:
            for threads in (int(t) for t in args.threads.split(",")):
                catf.set_threads(threads)
                ref = cpp[(name, threads)]
                for mode, line in time_scene(catf, model, map_path, tracks_path, int(frame), args).items():
                    head = {"bench": "latency", "language": "python", "mode": mode, "scene": name, "threads": threads,
                            "allocator_tuned": catf.allocator_tuned()}
                    print(json.dumps({**head, **line}), flush=True)
                    ok = ok and line["agents"] == ref["agents"]
                    print(json.dumps({"bench": "python_latency", "mode": mode, "scene": name, "threads": threads,
                                      "agents": line["agents"], "cpp_agents": ref["agents"],
                                      "cpp_p50_ms": ref["p50_ms"], "p50_ms": line["p50_ms"],
                                      "p50_vs_cpp": round(line["p50_ms"] / ref["p50_ms"], 3),
                                      "p99_vs_p50": round(line["p99_ms"] / line["p50_ms"], 3)}), flush=True)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
