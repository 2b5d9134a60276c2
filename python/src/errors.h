// Python exceptions for catf's C++ errors: catf.Error (a RuntimeError) at the root, one subclass
// per part, each carrying the C++ message (which names the file and the place).
#pragma once

#include <pybind11/pybind11.h>

namespace catf::python {

// Creates catf.Error, MapError, FeasibilityError, DataError and PredictorError in `m` and
// translates catf::Error and its part types to them, in every catf module.
void register_errors(pybind11::module_& m);

}  // namespace catf::python
