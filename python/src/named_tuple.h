// Result types as collections.namedtuple, created at import in the module that returns them.
#pragma once

#include <pybind11/pybind11.h>

#include <string>
#include <vector>

namespace catf::python {

// Creates the type `name` with `fields` in module `m` (its __module__ "catf", so results pickle).
inline void add_named_tuple(pybind11::module_& m, const char* name, const std::vector<std::string>& fields,
                            const char* doc) {
  namespace py = pybind11;
  py::list names;
  for (const std::string& f : fields) names.append(f);
  py::object type = py::module_::import("collections").attr("namedtuple")(name, names, py::arg("module") = "catf");
  type.attr("__doc__") = doc;
  m.attr(name) = type;
}

// Makes a value of that type.
template <class... Values>
pybind11::object make_named_tuple(const char* module, const char* name, Values&&... values) {
  return pybind11::module_::import(module).attr(name)(std::forward<Values>(values)...);
}

}  // namespace catf::python
