// catf._catf: the map, feasibility and dataset parts for Python (no libtorch; the predictor is
// catf._predictor, imported on first use). The package catf (catf/__init__.py) re-exports both.
#include "bindings.h"
#include "errors.h"

PYBIND11_MODULE(_catf, m) {
  pybind11::options options;  // each docstring's first line is its Python signature
  options.disable_function_signatures();
  m.doc() = "catf's C++ core: maps, the exact grid index, off-road rate, filter, metrics, tracks.";
  m.attr("__version__") = CATF_VERSION;
  catf::python::register_errors(m);
  catf::python::bind_map(m);
  catf::python::bind_offroad(m);
  catf::python::bind_feasibility(m);
  catf::python::bind_filter(m);
  catf::python::bind_metrics(m);
  catf::python::bind_tracks(m);
  catf::python::bind_predictions(m);
}
