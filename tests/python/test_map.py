"""catf.load_map, catf.Map and catf.GridIndex: the CLI's answers, shapes, dtypes, NaN, strided
input, big arrays, threads, the GIL."""

import gc
import threading
import time

import numpy as np
import pytest

import catf
from conftest import DEMO_MAP, catf_json, run_catf, shared


def uniform_points(extent, n, seed=2):
    min_x, min_y, max_x, max_y = extent
    rng = np.random.default_rng(seed)
    return rng.uniform([min_x - 5, min_y - 5], [max_x + 5, max_y + 5], size=(n, 2))


def test_map_attributes_match_map_info(demo_map):
    info = catf_json("map-info", "--map", DEMO_MAP)
    assert len(demo_map) == len(demo_map.polygons) == info["polygons"]
    assert demo_map.vertices == info["vertices"]
    e = info["extent"]
    assert demo_map.extent == (e["min_x"], e["min_y"], e["max_x"], e["max_y"])
    assert demo_map.skipped == [] and demo_map.format == "geojson" == info["format"]
    outer = demo_map.polygons[0].outer
    assert outer.dtype == np.float64 and outer.ndim == 2 and outer.shape[1] == 2


def test_polygon_views_are_read_only_and_keep_the_map_alive():
    polygon = catf.load_map(str(DEMO_MAP)).polygons[3]
    gc.collect()  # the Map has no other reference now
    outer = polygon.outer
    assert not outer.flags.writeable
    with pytest.raises(ValueError):
        outer[0, 0] = 1.0
    assert np.isfinite(outer).all() and isinstance(polygon.holes, list)


def test_load_map_errors_carry_the_cpp_message(tmp_path):
    with pytest.raises(catf.MapError, match="nowhere.osm"):
        catf.load_map(str(tmp_path / "nowhere.osm"))
    with pytest.raises(catf.Error, match="shapefile"):
        catf.load_map(str(DEMO_MAP), format="shapefile")
    bad = tmp_path / "bad.geojson"
    bad.write_text('{"type": "FeatureCollection", "features": [')
    with pytest.raises(catf.MapError, match="bad.geojson"):
        catf.load_map(str(bad))
    assert issubclass(catf.MapError, catf.Error) and issubclass(catf.Error, RuntimeError)


def test_loader_warnings_are_python_warnings(tmp_path):
    degrees = tmp_path / "degrees.geojson"  # looks like longitude/latitude, given no origin
    degrees.write_text('{"type":"FeatureCollection","features":[{"type":"Feature","properties":{},"geometry":'
                       '{"type":"Polygon","coordinates":[[[8.0,49.0],[8.001,49.0],[8.001,49.001],[8.0,49.0]]]}}]}')
    with pytest.warns(UserWarning, match="longitude/latitude"):
        m = catf.load_map(str(degrees))
    assert len(m.warnings) == 1


def test_objects_come_only_from_the_module(demo_map):
    # Without the guard, __new__ made an object with no C++ value, and its methods crashed.
    for cls, how in [(catf.GridIndex, "GridIndex.build"), (catf.Map, "load_map"), (catf.Polygon, "Map.polygons")]:
        with pytest.raises(TypeError, match=how):
            cls.__new__(cls)
        with pytest.raises(TypeError, match=how):
            cls()
    assert len(demo_map.polygons) > 0 and catf.GridIndex.build(demo_map).extent == demo_map.extent


def test_paths_with_a_nul_byte_are_refused(demo_index, tmp_path):
    path = str(tmp_path / "index\0junk")
    for call in (lambda: demo_index.save(path), lambda: catf.GridIndex.load(path), lambda: catf.load_map(path)):
        with pytest.raises(ValueError, match="null byte"):
            call()
    assert not (tmp_path / "index").exists()  # nothing written under the cut-short name


def test_drivable_matches_catf_query(demo_index, tmp_path):
    xy = uniform_points(demo_index.extent, 3000)
    points = tmp_path / "points.csv"
    points.write_text("x,y\n" + "".join(f"{x!r},{y!r}\n" for x, y in xy))
    answer = run_catf("query", "--map", DEMO_MAP, "--points", points).splitlines()[1:]
    cli = np.array([line.rsplit(",", 1)[1] == "1" for line in answer])
    got = demo_index.drivable(xy)
    assert got.dtype == np.bool_ and got.shape == (3000,)
    assert (got == cli).all() and 0 < got.sum() < len(got)


def test_drivable_forms(demo_index):
    xy = uniform_points(demo_index.extent, 1000)
    expected = demo_index.drivable(xy)
    assert (demo_index.drivable(xy[:, 0].copy(), xy[:, 1].copy()) == expected).all()
    assert (demo_index.drivable(xy.tolist()) == expected).all()
    assert demo_index.drivable(0.0, 0.0) is True and demo_index.drivable(100.0, 100.0) is False
    assert demo_index.drivable(np.array([0.0, 0.0])) is True
    grid = xy.reshape(10, 25, 4, 2)  # any (..., 2)
    assert (demo_index.drivable(grid) == expected.reshape(10, 25, 4)).all()
    assert demo_index.drivable(np.empty((0, 2))).shape == (0,)


def test_drivable_shape_errors(demo_index):
    with pytest.raises(ValueError, match=r"shape \(N, 2\).*\(5, 3\)"):
        demo_index.drivable(np.zeros((5, 3)))
    with pytest.raises(ValueError, match="shape"):
        demo_index.drivable(np.zeros(5))
    with pytest.raises(ValueError, match="same shape"):
        demo_index.drivable(np.zeros(5), np.zeros(4))


def test_drivable_dtypes(demo_index):
    xy = np.round(uniform_points(demo_index.extent, 500))
    expected = demo_index.drivable(xy)
    assert (demo_index.drivable(xy.astype(np.float32)) == expected).all()
    assert (demo_index.drivable(xy.astype(np.int32)) == expected).all()
    for bad in (xy.astype(bool), xy.astype(np.complex128), xy.astype(str), np.array([[object(), 1]])):
        with pytest.raises(TypeError, match="real numbers"):
            demo_index.drivable(bad)


@pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf])
def test_drivable_rejects_non_finite_points(demo_index, value):
    xy = uniform_points(demo_index.extent, 100)
    xy[42, 1] = value
    with pytest.raises(ValueError, match="point 42 is not finite"):
        demo_index.drivable(xy)
    with pytest.raises(ValueError, match="point 42"):
        demo_index.drivable(xy[:, 0].copy(), xy[:, 1].copy())


@pytest.mark.parametrize("where", [0, 8191, 8192, 19_999])  # the checks go in chunks of 8192 points
@pytest.mark.parametrize("threads", [1, 2])
def test_drivable_finds_the_first_non_finite_point_anywhere(demo_index, where, threads):
    xy = uniform_points(demo_index.extent, 20_000)
    xy[where, where % 2] = np.nan
    xy[-1, 0] = np.inf  # a later one is not the one named
    for args in ((xy,), (xy[:, 0].copy(), xy[:, 1].copy())):
        with pytest.raises(ValueError, match=f"point {where} is not finite"):
            demo_index.drivable(*args, threads=threads)
    assert demo_index.drivable(np.array([[1e308, -1e308]]))[0] == False  # noqa: E712 (finite, far away)


def test_drivable_strided_and_fortran_input(demo_index):
    xy = uniform_points(demo_index.extent, 4000)
    expected = demo_index.drivable(xy)
    assert (demo_index.drivable(xy[::2]) == expected[::2]).all()
    assert (demo_index.drivable(np.asfortranarray(xy)) == expected).all()
    assert (demo_index.drivable(np.ascontiguousarray(xy.T).T) == expected).all()
    assert (demo_index.drivable(xy[:, 0], xy[:, 1]) == expected).all()  # strided columns
    read_only = xy.copy()
    read_only.flags.writeable = False
    assert (demo_index.drivable(read_only) == expected).all()


def test_big_array_and_threads_agree(demo_index):
    xy = uniform_points(demo_index.extent, 1 << 22, seed=5)  # 4 M points, 64 MB
    one = demo_index.drivable(xy)
    for threads in (2, 3, 0):
        assert np.array_equal(demo_index.drivable(xy, threads=threads), one)
    assert np.array_equal(demo_index.drivable(xy[:, 0], xy[:, 1], threads=2), one)
    sample = np.random.default_rng(1).integers(0, len(xy), 2000)  # against single-point queries
    assert all(demo_index.drivable(float(xy[i, 0]), float(xy[i, 1])) == one[i] for i in sample)


def test_drivable_releases_the_gil(demo_index):
    xy = uniform_points(demo_index.extent, 1 << 23, seed=6)
    beats, done = [], threading.Event()

    def beat():  # Python code: it runs during the query only if the GIL is released
        while not done.is_set():
            beats.append(time.perf_counter())

    thread = threading.Thread(target=beat)
    thread.start()
    time.sleep(0.01)
    start = time.perf_counter()
    demo_index.drivable(xy)
    end = time.perf_counter()
    done.set()
    thread.join()
    during = [b for b in beats if start + 0.2 * (end - start) < b < end - 0.2 * (end - start)]
    assert len(during) > 10, f"no Python ran during a {1e3 * (end - start):.0f} ms query"


def test_index_save_load_and_the_cli(demo_index, tmp_path):
    path = tmp_path / "town.catfidx"
    demo_index.save(str(path))
    loaded = catf.GridIndex.load(str(path))
    xy = uniform_points(demo_index.extent, 2000)
    assert np.array_equal(loaded.drivable(xy), demo_index.drivable(xy))
    assert loaded.stats["cells"] == demo_index.stats["cells"] == loaded.stats["nx"] * loaded.stats["ny"]
    assert run_catf("query", "--map", path, "--xy", 0, 0).splitlines()[1] == "0,0,1"  # the CLI reads it
    cli_index = tmp_path / "cli.catfidx"
    run_catf("index", "--map", DEMO_MAP, "--out", cli_index)
    assert np.array_equal(catf.GridIndex.load(str(cli_index)).drivable(xy), demo_index.drivable(xy))
    (tmp_path / "junk.catfidx").write_bytes(b"CATFGRID" + b"\0" * 40)
    with pytest.raises(catf.MapError, match="junk.catfidx"):
        catf.GridIndex.load(str(tmp_path / "junk.catfidx"))
    with pytest.raises(ValueError, match="cell_size"):
        catf.GridIndex.build(catf.load_map(str(DEMO_MAP)), cell_size=-1)


def test_cell_size(demo_map, demo_index):
    coarse = catf.GridIndex.build(demo_map, cell_size=5.0)
    assert coarse.stats["cell_size"] == 5.0
    xy = uniform_points(demo_map.extent, 5000)
    assert np.array_equal(coarse.drivable(xy), demo_index.drivable(xy))


def test_real_lanelet2_map_matches_catf_query(tmp_path):
    osm = shared("interaction/DR_USA_Intersection_EP0.osm")
    m = catf.load_map(str(osm))
    index = catf.GridIndex.build(m)
    info = catf_json("map-info", "--map", osm)
    assert len(m) == info["polygons"] and len(m.skipped) == info["skipped"]
    xy = uniform_points(m.extent, 2000, seed=3)
    points = tmp_path / "points.csv"
    points.write_text("x,y\n" + "".join(f"{x!r},{y!r}\n" for x, y in xy))
    answer = run_catf("query", "--map", osm, "--points", points).splitlines()[1:]
    assert np.array_equal(index.drivable(xy), [line.endswith(",1") for line in answer])
    assert index.drivable(965.783, 988.577) is True  # the README's point


def test_an_array_larger_than_memory_raises_memory_error_naming_it(demo_index):
    # A zero-stride view of 2^40 points is 16 bytes to numpy and 16 TiB once made contiguous.
    huge = np.lib.stride_tricks.as_strided(np.zeros(2), shape=(2**40, 2), strides=(0, 8))
    with pytest.raises(MemoryError, match=r"points: an array of shape \(1099511627776, 2\) needs"):
        demo_index.drivable(huge)
    column = np.lib.stride_tricks.as_strided(np.zeros(1, dtype=np.float32), shape=(2**40,), strides=(0,))
    with pytest.raises(MemoryError, match=r"x: an array of shape \(1099511627776,\) needs"):
        demo_index.drivable(column, column)
