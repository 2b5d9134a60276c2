#include "errors.h"

#include "catf/common/error.h"
#include "catf/dataset/error.h"
#include "catf/feasibility/error.h"
#include "catf/map/error.h"

namespace py = pybind11;

namespace catf::python {

namespace {

// Each exception class, created once per interpreter (the module is not reloaded).
struct Classes {
  py::object error, map, feasibility, data;
};

Classes& classes() {
  static Classes* c = new Classes();  // never destroyed: the interpreter owns the objects
  return *c;
}

py::object subclass(py::module_& m, const char* name, const py::object& base, const char* doc) {
  py::object cls = py::reinterpret_steal<py::object>(
      PyErr_NewExceptionWithDoc((std::string("catf.") + name).c_str(), doc, base.ptr(), nullptr));
  if (!cls) throw py::error_already_set();
  m.attr(name) = cls;
  return cls;
}

}  // namespace

void register_errors(py::module_& m) {
  Classes& c = classes();
  c.error = subclass(m, "Error", py::reinterpret_borrow<py::object>(PyExc_RuntimeError),
                     "The root of every error catf raises from its C++ library (catf::Error): bad input or a "
                     "failed operation. The message names the file and the place.");
  c.map = subclass(m, "MapError", c.error, "A map or grid index could not be read, built or written (catf::map).");
  c.feasibility = subclass(m, "FeasibilityError", c.error, "Bad predictions or ground truth (catf::feasibility).");
  c.data = subclass(m, "DataError", c.error, "Tracks could not be read (catf::dataset).");
  // PredictorError lives here too, so that catf.PredictorError exists before libtorch is loaded;
  // the predictor module translates to it.
  subclass(m, "PredictorError", c.error, "A model could not be loaded or run (catf::predictor).");
  py::register_exception_translator([](std::exception_ptr p) {
    if (!p) return;
    const Classes& k = classes();
    try {
      std::rethrow_exception(p);
    } catch (const catf::map::MapError& e) {
      PyErr_SetString(k.map.ptr(), e.what());
    } catch (const catf::feasibility::FeasibilityError& e) {
      PyErr_SetString(k.feasibility.ptr(), e.what());
    } catch (const catf::dataset::DataError& e) {
      PyErr_SetString(k.data.ptr(), e.what());
    } catch (const catf::Error& e) {
      PyErr_SetString(k.error.ptr(), e.what());
    }
  });
}

}  // namespace catf::python
