"""Eight Python threads sharing one GridIndex and one Predictor: every answer the same as one
thread's (the bindings release the GIL; Predictor.predict serialises its calls), and a few hundred
more predictions do not grow resident memory."""
import threading

import numpy as np

import catf

FRAME = 60


def resident_mib():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * 4096 / 2**20


def test_eight_threads_share_an_index_and_a_predictor(town):
    map_path, tracks_path = town
    catf.set_threads(1)
    model = catf.Predictor.load()
    index = catf.GridIndex.build(catf.load_map(str(map_path)))
    tracks = catf.read_tracks(str(tracks_path))
    rng = np.random.default_rng(3)
    lo_x, lo_y, hi_x, hi_y = index.extent
    xy = rng.uniform([lo_x, lo_y], [hi_x, hi_y], size=(20000, 2))
    want_index = index.drivable(xy)
    want = model.predict(index, tracks, FRAME)
    errors, counts = [], []

    def work(seed):
        r = np.random.default_rng(seed)
        n = 0
        for _ in range(6):
            part = r.integers(0, len(xy), size=3000)
            if not np.array_equal(index.drivable(xy[part]), want_index[part]):
                errors.append(f"thread {seed}: index answers differ")
            got = model.predict(index, tracks, FRAME)
            if not (np.array_equal(got.trajectories, want.trajectories) and np.array_equal(got.confidences, want.confidences)):
                errors.append(f"thread {seed}: forecasts differ")
            n += 1
        counts.append(n)

    threads = [threading.Thread(target=work, args=(s,)) for s in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == [] and sum(counts) == 48
    # Memory: after the warm-up above, 100 more predictions stay within 64 MiB of where they start.
    before = resident_mib()
    for _ in range(100):
        model.predict(index, tracks, FRAME)
    assert resident_mib() - before < 64
