// numpy in and out without copies: float64 C-contiguous arrays are read in place; anything else
// numeric (float32, integers, a strided view, a list) is converted once. Shape and value errors
// raise ValueError, non-numeric dtypes TypeError, naming the argument.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "catf/map/geometry.h"

namespace catf::python {

namespace py = pybind11;

using Doubles = py::array_t<double, py::array::c_style | py::array::forcecast>;
using Flags = py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>;

// A numpy array of real numbers as C-contiguous float64 (the same object when it already is).
Doubles as_doubles(const py::handle& value, const char* name);
// 0/1 flags (bool or integer dtype) as C-contiguous uint8; ValueError on any other value.
Flags as_flags(const py::handle& value, const char* name);

// Throws ValueError unless `a` has `pattern`'s shape: one entry per dimension, -1 for any size
// (`text` is how the message writes it, "(N, K, T, 2)").
void check_shape(const py::array& a, const char* name, const std::vector<py::ssize_t>& pattern, const char* text);
// The shape as Python writes it: "(4, 3)".
std::string shape_text(const py::array& a);

// Index of the first value that is NaN or infinite, or n.
std::size_t first_non_finite(const double* values, std::size_t n);
// Throws ValueError naming the first non-finite value of `a` by its index ("xy[12, 1] is nan").
void require_finite(const Doubles& a, const char* name);

// The points of a C-contiguous float64 array whose last dimension is 2, in place.
inline const map::Point* as_points(const Doubles& a) { return reinterpret_cast<const map::Point*>(a.data()); }
static_assert(sizeof(map::Point) == 2 * sizeof(double), "catf::map::Point must be two packed doubles");

// A new bool array of `shape`, and its bytes for the C++ calls that write 0/1.
py::array_t<bool> bool_array(const std::vector<py::ssize_t>& shape);
inline std::uint8_t* bytes_of(py::array_t<bool>& a) { return reinterpret_cast<std::uint8_t*>(a.mutable_data()); }

// Clears the array's writeable flag.
void make_read_only(const py::array& a);
// A read-only array over memory owned by `owner` (kept alive by the array).
py::array read_only_view(const double* data, const std::vector<py::ssize_t>& shape, const py::handle& owner);

// A 1-D array holding a copy of `values`.
template <class T>
py::array_t<T> to_array(const std::vector<T>& values) {
  py::array_t<T> a(static_cast<py::ssize_t>(values.size()));
  std::copy(values.begin(), values.end(), a.mutable_data());
  return a;
}

}  // namespace catf::python
