// catf._predictor: catf.Predictor (libtorch), a module of its own so that `import catf` does not
// load libtorch; catf/__init__.py imports it on first use of catf.Predictor.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstdlib>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "catf/map/grid_index.h"
#include "catf/predictor/features.h"
#include "catf/predictor/online_confidence.h"
#include "catf/predictor/predictor.h"
#include "named_tuple.h"
#include "tracks.h"
#include "evaluate.h"
#include "guards.h"

namespace py = pybind11;

namespace catf::python {

namespace {

using predictor::Predictor;

// The map a prediction reads: a Map (its index given or built here) or a GridIndex alone (no lane
// boundaries drawn in the raster, as `catf predict` with a saved index).
struct MapInput {
  const map::DrivableMap* drivable = nullptr;
  const map::GridIndex* given = nullptr;
  std::optional<map::GridIndex> built;
  const map::GridIndex& index() const { return built ? *built : *given; }  // no pointer into itself: movable
};

MapInput map_input(const py::object& map_or_index, const py::object& index) {
  MapInput in;
  if (py::isinstance<map::GridIndex>(map_or_index)) {
    if (!index.is_none()) throw py::value_error("give index= only with a catf.Map");
    in.given = &map_or_index.cast<const map::GridIndex&>();
    return in;
  }
  if (!py::isinstance<map::DrivableMap>(map_or_index))
    throw py::type_error("map must be a catf.Map or a catf.GridIndex");
  in.drivable = &map_or_index.cast<const map::DrivableMap&>();
  if (!index.is_none()) {
    if (!py::isinstance<map::GridIndex>(index)) throw py::type_error("index must be a catf.GridIndex");
    in.given = &index.cast<const map::GridIndex&>();
  } else {
    py::gil_scoped_release release;
    in.built.emplace(map::GridIndex::build(*in.drivable));
  }
  return in;
}

// The features of every agent with enough history at file frame `frame` of each scene (of
// `scene` only, if given), or at each scene's busiest frame without one, as catf predict builds
// them, into `features` (cleared first; its buffers are reused).
void features_at(const predictor::FeatureSpec& spec, const predictor::MapContext& context, const Tracks& tracks,
                 const std::optional<std::int64_t>& frame, const std::optional<std::string>& scene,
                 predictor::Features& features) {
  features.clear();
  features.spec = spec;
  bool seen = false;
  const unsigned threads = static_cast<unsigned>(predictor::threads());  // the raster's, as libtorch's
  for (std::size_t r = 0; r < tracks.recordings.size(); ++r) {
    const dataset::Recording& rec = tracks.recordings[r];
    if (scene && rec.scene_id != *scene) continue;
    seen = true;
    const std::int64_t local = frame ? *frame - rec.first_frame_id : predictor::busiest_frame(rec, spec);
    const auto refs = predictor::agents_at_frame(rec, static_cast<std::uint32_t>(r), local, spec);
    if (!refs.empty()) predictor::append_features(features, tracks.recordings, refs, context, 0, threads);
  }
  if (scene && !seen) throw predictor::PredictorError("no scene '" + *scene + "' in " + tracks.path);
  if (features.count == 0)
    throw predictor::PredictorError(tracks.path + ": no agent has " + std::to_string(spec.history) +
                                    " frames of history " + (frame ? "at frame " + std::to_string(*frame) : "at any frame"));
}

py::object forecast_tuple(const std::vector<predictor::AgentForecast>& forecasts, std::size_t K, std::size_t T) {
  const auto n = static_cast<py::ssize_t>(forecasts.size());
  py::array_t<double> xy({n, static_cast<py::ssize_t>(K), static_cast<py::ssize_t>(T), py::ssize_t{2}});
  py::array_t<double> conf({n, static_cast<py::ssize_t>(K)});
  py::array_t<std::int64_t> frames(n);
  py::list agent_ids, scene_ids;
  for (std::size_t i = 0; i < forecasts.size(); ++i) {
    const predictor::AgentForecast& f = forecasts[i];
    if (f.hypotheses() != K || f.steps != T) throw predictor::PredictorError("predict: forecasts of unequal size");
    if (K > 0 && T > 0) std::copy(&f.xy[0].x, &f.xy[0].x + 2 * K * T, xy.mutable_data() + i * K * T * 2);
    std::copy(f.confidences.begin(), f.confidences.end(), conf.mutable_data() + i * K);
    frames.mutable_data()[i] = f.frame_id;
    agent_ids.append(f.agent_id);
    scene_ids.append(f.scene_id);
  }
  return make_named_tuple("catf._predictor", "Forecast", xy, conf, agent_ids, scene_ids, frames);
}

py::object forecasts_of(const Predictor& model, std::vector<predictor::AgentForecast> forecasts) {
  return forecast_tuple(forecasts, static_cast<std::size_t>(model.config().hypotheses()),
                        static_cast<std::size_t>(model.config().future));
}

// A map ready for predictions: its index (given or built) and the raster's map layer.
struct PreparedMap {
  PreparedMap(const py::object& map_or_index, const py::object& index, const predictor::FeatureSpec& spec)
      : in(map_input(map_or_index, index)), context(in.drivable, in.index(), spec) {}
  MapInput in;
  predictor::MapContext context;
};

// Predictor.predict's memory of the last map it was given, so that a loop calling it on one map
// draws the map layer (and builds the index, without index=) once. Weak references: the entry
// keeps nothing alive, and an object that died (whose address may be reused) never matches.
// Read and written with the GIL held; never destroyed (it holds Python objects).
struct LastMap {
  py::weakref model, map, index;  // index: None when none was given
  bool has_index = false;
  std::shared_ptr<const PreparedMap> prepared;

  bool matches(const py::object& m, const py::object& mp, const py::object& ix) const {
    if (!prepared || model().ptr() != m.ptr() || map().ptr() != mp.ptr()) return false;
    return has_index ? index().ptr() == ix.ptr() : ix.is_none();
  }
};

std::shared_ptr<const PreparedMap> prepared_map(const py::object& self, const py::object& map_or_index,
                                                const py::object& index) {
  static LastMap* last = new LastMap;
  if (last->matches(self, map_or_index, index)) return last->prepared;
  auto prepared = std::make_shared<const PreparedMap>(map_or_index, index, self.cast<const Predictor&>().feature_spec());
  last->model = py::weakref(self);
  last->map = py::weakref(map_or_index);
  last->has_index = !index.is_none();
  last->index = last->has_index ? py::weakref(index) : py::weakref();
  last->prepared = prepared;
  return prepared;
}

py::object predict(const py::object& self, const py::object& map_or_index, const Tracks& tracks,
                   const std::optional<std::int64_t>& frame,
                   const py::object& index, const std::optional<std::string>& scene, std::size_t batch) {
  if (batch < 1) throw py::value_error("batch must be a positive integer");
  const Predictor& model = self.cast<const Predictor&>();
  const std::shared_ptr<const PreparedMap> prepared = prepared_map(self, map_or_index, index);
  std::vector<predictor::AgentForecast> forecasts;
  {
    py::gil_scoped_release release;
    predictor::Features features;
    features_at(model.feature_spec(), prepared->context, tracks, frame, scene, features);
    forecasts = model.predict(features, batch);
  }
  return forecasts_of(model, std::move(forecasts));
}

// Predictor.session(map): a planner's loop on one map. The map's index and the raster's map
// layer are made once, and the feature buffers are reused from call to call; it holds the model
// and the map, so they live as long as it does. Calls from several threads take turns.
class Session {
 public:
  Session(py::object model, const py::object& map_or_index, const py::object& index,
          const std::optional<double>& confidence_adapt)
      : model_ref_(std::move(model)), map_ref_(map_or_index), index_ref_(index),
        model_(model_ref_.cast<const Predictor&>()), map_(map_or_index, index, model_.feature_spec()) {
    const double prior = confidence_adapt.value_or(model_.config().confidence_adapt);
    if (!(prior >= 0.0)) throw py::value_error("confidence_adapt must be >= 0");
    if (prior > 0.0 && model_.config().hypotheses() > 1) online_.emplace(prior, model_.config().future);
  }

  py::object predict(const Tracks& tracks, const std::optional<std::int64_t>& frame,
                     const std::optional<std::string>& scene, std::size_t batch) {
    if (batch < 1) throw py::value_error("batch must be a positive integer");
    std::vector<predictor::AgentForecast> forecasts;
    {
      py::gil_scoped_release release;
      const std::lock_guard<std::mutex> lock(mutex_);
      features_at(model_.feature_spec(), map_.context, tracks, frame, scene, features_);
      forecasts = model_.predict(features_, batch);
      if (online_) online_->update(features_, tracks.recordings, forecasts);
    }
    return forecasts_of(model_, std::move(forecasts));
  }

  // The outcomes learnt from so far (0 with the recalibration off).
  std::size_t outcomes() {
    const std::lock_guard<std::mutex> lock(mutex_);
    return online_ ? online_->outcomes() : 0;
  }

 private:
  py::object model_ref_, map_ref_, index_ref_;  // keep what the C++ members point to alive
  const Predictor& model_;
  PreparedMap map_;
  predictor::Features features_;
  std::optional<predictor::OnlineConfidence> online_;  // the confidences recalibrated online
  std::mutex mutex_;
};

constexpr const char* kPredictDoc = R"(predict(map, tracks, frame=None, *, index=None, scene=None, batch=256) -> Forecast

K hypotheses with confidences for every agent with enough history at `frame` (the file's frame
number, as `catf predict --frame`), in each scene of `tracks` (or only `scene`, a scene_id).
Without a frame, each scene's busiest frame (the earliest with the most such agents), as
`catf predict` without --frame.
map: a catf.Map (its index built here unless given as index=) or a catf.GridIndex (then no lane
boundaries are drawn in the model's raster). The GIL is released while it runs.

Returns the named tuple Forecast(trajectories, confidences, agent_ids, scene_ids, frame_ids):
trajectories (N, K, T, 2) float64 in the map frame, confidences (N, K) summing to 1 per agent,
agent_ids and scene_ids lists of N str, frame_ids (N,) int64. Ready for catf.offroad_rate and
catf.filter. Raises catf.PredictorError when no agent has the history the model reads.)";

constexpr const char* kSessionDoc = R"(session(map, *, index=None, confidence_adapt=None) -> PredictorSession

A planner's loop on one map: session.predict(tracks, frame=None, *, scene=None, batch=256) gives
what predict(map, tracks, frame, index=index) gives, with the map's index (built once here unless
given) and the raster's map layer made once, and the feature buffers reused from call to call
(docs/python.md, "Latency"). The session keeps the model and the map alive. As the tracks grow,
it recalibrates the confidences online as catf eval does: each call first learns, from the
agents' observed positions, whether the top hypothesis of its forecasts whose horizon has passed
was the closest, then shifts the new forecasts' top confidence (stopped and moving agents apart;
the trajectories and the ranking unchanged). confidence_adapt: the prior's strength (None: the
model's, 10 for the bundled ones; 0: off, the confidences are predict's). session.outcomes
counts what it has learnt from.)";

void bind_session(py::module_& m) {
  py::class_<Session>(m, "PredictorSession", "Predictor.session(map): predictions on one map, call after call.")
      .def("predict", &Session::predict, py::arg("tracks"), py::arg("frame") = py::none(), py::kw_only(),
           py::arg("scene") = py::none(), py::arg("batch") = 256,
           "predict(tracks, frame=None, *, scene=None, batch=256) -> Forecast\n\nAs Predictor.predict on the "
           "session's map, the confidences recalibrated by the outcomes seen so far. The GIL is released "
           "while it runs; calls from several threads take turns.")
      .def_property_readonly("outcomes", &Session::outcomes,
                             "The resolved forecasts the confidences have learnt from (0 with confidence_adapt=0).");
}

void bind_predictor(py::module_& m) {
  py::class_<Predictor> cls(m, "Predictor",
                        "A trained CATF model (or the constant-velocity baseline) predicting K "
                        "trajectories with confidences per agent (libtorch, CPU).");
  cls.def_static(
          "load",
          [](const std::optional<std::string>& path) {
            if (path) checked_path(*path);
            py::gil_scoped_release release;
            return path ? Predictor::load(*path) : Predictor::load_default();
          },
          py::arg("path") = py::none(),
          "load(path=None) -> Predictor\n\nLoads a model file written by `catf train`; None loads the bundled "
          "default model (catf_cpu, found beside the library or in $CATF_MODEL_DIR). Raises catf.PredictorError "
          "naming the file when it is missing, truncated, corrupted or of another version.")
      .def_static("constant_velocity", &Predictor::constant_velocity, py::arg("history") = 10, py::arg("future") = 50,
                  "constant_velocity(history=10, future=50) -> Predictor\n\nThe constant-velocity baseline: one "
                  "hypothesis continuing each agent's velocity at the frame.")
      .def("predict", &predict, py::arg("map"), py::arg("tracks"), py::arg("frame") = py::none(), py::kw_only(),
           py::arg("index") = py::none(), py::arg("scene") = py::none(), py::arg("batch") = 256, kPredictDoc)
      .def(
          "session",
          [](py::object self, const py::object& map, const py::object& index, const std::optional<double>& confidence_adapt) {
            return std::make_unique<Session>(std::move(self), map, index, confidence_adapt);
          },
          py::arg("map"), py::kw_only(), py::arg("index") = py::none(), py::arg("confidence_adapt") = py::none(),
          kSessionDoc)
      .def_property_readonly(
          "kind", [](const Predictor& p) { return std::string(predictor::kind_name(p.config().kind)); },
          "The model's kind, e.g. 'catf'.")
      .def_property_readonly(
          "hypotheses", [](const Predictor& p) { return p.config().hypotheses(); }, "K, hypotheses per agent.")
      .def_property_readonly(
          "history", [](const Predictor& p) { return p.config().history; }, "Frames of history read (before t).")
      .def_property_readonly(
          "future", [](const Predictor& p) { return p.config().future; }, "T, steps predicted.")
      .def_property_readonly(
          "dt", [](const Predictor& p) { return p.config().dt; }, "Seconds per step.")
      .def_property_readonly("parameters", &Predictor::parameters, "Learnable numbers (0 for constant velocity).")
      .def_property_readonly(
          "path", [](const Predictor& p) { return p.info().path; }, "The model file read ('cv' for constant velocity).")
      .def("__repr__", [](const Predictor& p) {
        return "<catf.Predictor " + std::string(predictor::kind_name(p.config().kind)) + " '" + p.info().path +
               "': K=" + std::to_string(p.config().hypotheses()) + ", T=" + std::to_string(p.config().future) + ">";
      });
  bind_evaluate(cls);
}

// PredictorError becomes catf.PredictorError (created by catf._catf, which translates the rest).
void register_predictor_error() {
  static PyObject* error = py::object(py::module_::import("catf._catf").attr("PredictorError")).release().ptr();
  py::register_exception_translator([](std::exception_ptr p) {
    if (!p) return;
    try {
      std::rethrow_exception(p);
    } catch (const predictor::PredictorError& e) {
      PyErr_SetString(error, e.what());
    }
  });
}

}  // namespace

}  // namespace catf::python

PYBIND11_MODULE(_predictor, m) {
  namespace cp = catf::python;
  pybind11::options options;  // each docstring's first line is its Python signature
  options.disable_function_signatures();
  m.doc() = "catf's predictor (libtorch): catf.Predictor.";
  cp::register_predictor_error();  // imports catf._catf: Map, GridIndex and Tracks are registered there
  cp::add_named_tuple(m, "Forecast", {"trajectories", "confidences", "agent_ids", "scene_ids", "frame_ids"},
                      "Predictor.predict's result: trajectories (N, K, T, 2), confidences (N, K), agent_ids, "
                      "scene_ids and frame_ids of the N agents.");
  // As the catf commands do (catf/predictor/runtime.h): without it a 100-agent call took 6,800
  // page faults and ran 2.5x slower than from C++ (docs/python.md, "Latency").
  const char* tune = std::getenv("CATF_TUNE_ALLOCATOR");
  if (!tune || std::string(tune) != "0") catf::predictor::tune_allocator();
  cp::bind_session(m);
  cp::bind_predictor(m);
  cp::made_only_by(m.attr("Predictor"), "Predictor.load or Predictor.constant_velocity");
  cp::made_only_by(m.attr("PredictorSession"), "Predictor.session");
  m.def("allocator_tuned", &catf::predictor::allocator_tuned,
        "allocator_tuned() -> bool\n\nWhether glibc's malloc keeps freed memory for reuse (catf::predictor::tune_allocator), "
        "as it does once catf's predictor is loaded unless CATF_TUNE_ALLOCATOR=0 was set (docs/python.md, 'Latency').");
  m.def("set_threads", &catf::predictor::set_threads, py::arg("threads"),
        "set_threads(threads) -> int\n\nThreads for libtorch's intra-op parallelism; 0 (auto): every core when "
        "OMP_WAIT_POLICY=PASSIVE is set, else 1 (docs/cli.md, 'Threads'). Returns the number set.");
}
