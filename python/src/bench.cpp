// catf._bench, a module of its own (the package exports no benchmark helper): time_drivable, the
// C++ batch call timed on the caller's arrays, so that bench/python_bench.py compares
// GridIndex.drivable from Python with the raw call in one run.
#include <chrono>
#include <limits>

#include "arrays.h"
#include "bindings.h"
#include "catf/map/grid_index.h"

namespace catf::python {

namespace {

void bind_bench(py::module_& m) {
  m.def(
      "time_drivable",
      [](const map::GridIndex& index, const Doubles& xy, unsigned threads, int repeats) {
        check_shape(xy, "xy", {-1, 2}, "(N, 2)");
        const std::size_t n = static_cast<std::size_t>(xy.shape(0));
        std::vector<std::uint8_t> out(n);
        double best = std::numeric_limits<double>::infinity();
        py::gil_scoped_release release;
        for (int r = 0; r < repeats; ++r) {
          const auto start = std::chrono::steady_clock::now();
          if (threads == 1)
            index.drivable(as_points(xy), n, out.data());
          else
            index.drivable_parallel(as_points(xy), n, out.data(), threads);
          best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
        }
        return best;
      },
      py::arg("index"), py::arg("xy"), py::arg("threads") = 1, py::arg("repeats") = 3,
      "time_drivable(index, xy, threads=1, repeats=3) -> float\n\nFor benchmarks: the best of `repeats` "
      "wall times (s) of the C++ batch query GridIndex::drivable (or drivable_parallel) on xy, (N, 2) "
      "float64, into a buffer allocated once, with no Python in between.");
}

}  // namespace

}  // namespace catf::python

PYBIND11_MODULE(_bench, m) {
  m.doc() = "catf's benchmark helpers (bench/python_bench.py): not part of the package's interface.";
  pybind11::module_::import("catf._catf");  // GridIndex is registered there
  catf::python::bind_bench(m);
}
