"""catf from Python: exact drivability, off-road rate, filter and metrics of predictions held in
numpy, track readers and the CATF predictor. Reference: docs/python.md.

    import catf
    index = catf.GridIndex.build(catf.load_map("DR_USA_Intersection_EP0.osm"))
    index.drivable(xy)                                   # (N, 2) float64 -> (N,) bool
    catf.offroad_rate(index, trajectories, confidences)  # (N, K, T, 2), (N, K) -> dict

Errors from the C++ library raise catf.Error (or a subclass) with its message.
"""

from ._catf import (  # noqa: F401
    DataError,
    Error,
    FeasibilityError,
    Filtered,
    GridIndex,
    Map,
    MapError,
    Polygon,
    PredictorError,
    Tracks,
    __version__,
    feasibility,
    filter,
    load_map,
    metrics,
    offroad_rate,
    read_predictions,
    read_tracks,
    snap_to_road,
)

for _type in (DataError, Error, FeasibilityError, Filtered, GridIndex, Map, MapError, Polygon, PredictorError, Tracks):
    _type.__module__ = "catf"  # as users name them (help, repr)
del _type

# The predictor links libtorch (about a second to load): imported on first use only (PEP 562).
_PREDICTOR_NAMES = ("Predictor", "Forecast", "set_threads", "allocator_tuned")


def __getattr__(name):
    if name in _PREDICTOR_NAMES:
        from . import _predictor

        for type_ in (_predictor.Predictor, _predictor.Forecast):
            type_.__module__ = "catf"
        return getattr(_predictor, name)
    raise AttributeError(f"module 'catf' has no attribute '{name}'")


def __dir__():
    return sorted(list(globals()) + list(_PREDICTOR_NAMES))


__all__ = [
    "DataError", "Error", "FeasibilityError", "Filtered", "Forecast", "GridIndex", "Map", "MapError",
    "Polygon", "Predictor", "PredictorError", "Tracks", "feasibility", "filter", "load_map", "metrics",
    "offroad_rate", "read_predictions", "read_tracks", "set_threads", "allocator_tuned", "snap_to_road",
]
