// Predictor.evaluate (evaluate.cpp), bound onto catf.Predictor by the _predictor module.
#pragma once

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "catf/predictor/predictor.h"

namespace catf::python {

void bind_evaluate(pybind11::class_<predictor::Predictor>& cls);

}  // namespace catf::python
