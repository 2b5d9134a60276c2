// The parts of the catf._catf module, one file each.
#pragma once

#include <pybind11/pybind11.h>

namespace catf::python {

void bind_map(pybind11::module_& m);      // load_map, Map, Polygon, GridIndex (map.cpp)
void bind_offroad(pybind11::module_& m);  // offroad_rate (offroad.cpp)
void bind_feasibility(pybind11::module_& m);  // feasibility (feasibility.cpp)
void bind_filter(pybind11::module_& m);   // filter (filter.cpp)
void bind_metrics(pybind11::module_& m);  // metrics (metrics.cpp)
void bind_tracks(pybind11::module_& m);   // read_tracks, Tracks (tracks.cpp)
void bind_predictions(pybind11::module_& m);  // read_predictions (predictions.cpp)

}  // namespace catf::python
