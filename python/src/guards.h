// Guards shared by the bindings against what pybind11 would let through.
#pragma once

#include <pybind11/pybind11.h>

#include <string>

namespace catf::python {

// A path as given, or ValueError when it holds a NUL byte: the system reads a path as a C string,
// which would end there and name another file (Python's own open() refuses them too).
inline const std::string& checked_path(const std::string& path) {
  const std::size_t nul = path.find('\0');
  if (nul != std::string::npos)
    throw pybind11::value_error("embedded null byte in path '" + path.substr(0, nul) + "\\0...'");
  return path;
}

// A distance in metres as given, or ValueError naming `name` outside 0..100 (NaN too): the
// filter's tolerance and snap, as the CLI bounds them.
inline double checked_metres(const char* name, double value) {
  if (!(value >= 0.0) || value > 100.0) throw pybind11::value_error(std::string(name) + " must be 0..100 metres");
  return value;
}

// Makes `T()` and `T.__new__(T)` of the class `type` raise TypeError saying how its objects are
// made (`how`). Without it `__new__` makes an object with no C++ value in it, and a method called
// on that one crashes. The module's own functions create objects without calling __new__.
inline void made_only_by(const pybind11::object& type, const std::string& how) {
  namespace py = pybind11;
  const std::string message = "catf." + py::str(type.attr("__name__")).cast<std::string>() + " objects come from " + how;
  py::cpp_function make([message](const py::args&, const py::kwargs&) -> py::object { throw py::type_error(message); },
                        py::name("__new__"), py::scope(type));
  type.attr("__new__") = py::staticmethod(make);
}

}  // namespace catf::python
