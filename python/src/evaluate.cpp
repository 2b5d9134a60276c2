// Predictor.evaluate: catf eval from Python. The same samples (predictor::Corpus over
// manifests, with its feature cache) and the same evaluation (predictor::evaluate), so the dict
// has catf eval --json's keys and values.
#include "evaluate.h"

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "catf/common/json.h"
#include "catf/predictor/corpus.h"
#include "catf/predictor/evaluate.h"
#include "guards.h"

namespace py = pybind11;

namespace catf::python {

namespace {

using predictor::Predictor;

constexpr const char* kEvaluateDoc = R"(evaluate(data, *, split='test', max_samples=0, stride=10, gaps=False, filter=False, lam=10.0, hard=False, keep=0, snap=3.0, unmapped='count', confidence_adapt=None, cache=None) -> dict

catf eval --json for this model: the paper's metrics over every sample of a split of the
recordings that `data` (a manifest's path, or a list of them, as --data takes) lists, each on its
own map. The keys are catf eval's: samples, minADE_K, minFDE_K, offroad_rate_K, nll, the moving /
parked / parked_off_map groups, confidence_ece, kinematic_rate_K, collision_rate_K, ... (docs/cli.md, "catf eval"),
and model, split, filter, confidence_adapt and predict_s. split: 'test', 'val', 'train' or 'all'. gaps: samples
whose tracks have missing frames count too (--gaps). filter: the hypotheses reweighted first
(--filter, with --lambda lam, --hard, --keep, --snap). confidence_adapt: the online
recalibration's prior (--confidence-adapt; None: the model's, 0: off). cache: the feature cache's directory (None: as the
commands find it; '' for none). The GIL is released while it runs.)";

dataset::Split split_of(const std::string& name) {
  try {
    return dataset::parse_split_or_all(name);
  } catch (const dataset::DataError& e) {
    throw py::value_error(e.what());
  }
}

std::vector<std::string> manifests_of(const py::object& data) {
  std::vector<std::string> out;
  if (py::isinstance<py::str>(data)) {
    out.push_back(data.cast<std::string>());
  } else {
    for (const py::handle& item : data) {
      if (!py::isinstance<py::str>(item)) throw py::type_error("data must be a manifest's path or a list of them");
      out.push_back(item.cast<std::string>());
    }
  }
  if (out.empty()) throw py::value_error("data names no manifest");
  for (const std::string& m : out) checked_path(m);
  return out;
}

struct Request {
  dataset::Split split = dataset::Split::Test;
  std::size_t max_samples = 0;
  predictor::CorpusOptions corpus;
  bool gaps = false;
  std::optional<feasibility::FilterOptions> filter;
  feasibility::Unmapped unmapped = feasibility::Unmapped::Count;
  double confidence_adapt = -1.0;  // < 0: the model's
};

// The evaluation as catf eval --json writes it, without the benchmark cases' miss rates.
std::string evaluate_json(const Predictor& model, const std::vector<std::string>& manifests, Request r,
                          const std::string& split) {
  std::vector<predictor::RecordingFile> files = predictor::read_manifests(manifests, r.corpus.label);
  predictor::FeatureSpec spec = predictor::FeatureSpec::of(model.config(), true);
  if (r.gaps) spec.partial_history = spec.partial_future = true;
  predictor::Corpus corpus(std::move(files), spec, std::move(r.corpus));
  const predictor::Features features = corpus.features(r.split, r.max_samples);
  if (features.count == 0) corpus.no_samples(split);
  predictor::EvaluateOptions options;
  options.checks.unmapped = r.unmapped;
  if (r.filter) options.filter = &*r.filter;
  options.source = &corpus;
  options.confidence_adapt = r.confidence_adapt < 0.0 ? model.config().confidence_adapt : r.confidence_adapt;
  const predictor::Evaluation e = predictor::evaluate(model, features, corpus.indexes(), options);
  json::Writer out;
  out.begin_object();
  e.metrics.report_json(out);
  out.field("model", model.info().path).field("split", split).field("filter", r.filter.has_value());
  out.field("confidence_adapt", options.confidence_adapt);
  return out.field_fixed("predict_s", e.predict_s, 3).end_object().take();
}

py::dict evaluate(const Predictor& model, const py::object& data, const std::string& split, long max_samples,
                  long stride, bool gaps, bool filter, double lam, bool hard, long keep, double snap,
                  const std::string& unmapped, const std::optional<double>& confidence_adapt,
                  const std::optional<std::string>& cache) {
  if (max_samples < 0) throw py::value_error("max_samples must be >= 0");
  if (stride < 1) throw py::value_error("stride must be at least 1");
  if (keep < 0) throw py::value_error("keep must be >= 0");
  if (!(lam >= 0.0)) throw py::value_error("lam must be >= 0");
  checked_metres("snap", snap);
  if (confidence_adapt && !(*confidence_adapt >= 0.0)) throw py::value_error("confidence_adapt must be >= 0");
  if (unmapped != "count" && unmapped != "exclude") throw py::value_error("unmapped must be 'count' or 'exclude'");
  Request r;
  r.split = split_of(split);
  r.max_samples = static_cast<std::size_t>(max_samples);
  r.corpus.stride = static_cast<int>(stride);
  r.corpus.cache_dir = cache ? checked_path(*cache) : predictor::default_cache_dir();
  r.gaps = gaps;
  if (filter) {
    r.filter.emplace();
    r.filter->lambda = lam;
    r.filter->hard = hard;
    r.filter->keep = static_cast<std::size_t>(keep);
    r.filter->snap = snap;
  }
  r.unmapped = feasibility::parse_unmapped(unmapped);
  if (confidence_adapt) r.confidence_adapt = *confidence_adapt;
  const std::vector<std::string> manifests = manifests_of(data);
  std::string text;
  {
    py::gil_scoped_release release;
    text = evaluate_json(model, manifests, std::move(r), split);
  }
  return py::module_::import("json").attr("loads")(text).cast<py::dict>();
}

}  // namespace

void bind_evaluate(py::class_<Predictor>& cls) {
  cls.def("evaluate", &evaluate, py::arg("data"), py::kw_only(), py::arg("split") = "test", py::arg("max_samples") = 0,
          py::arg("stride") = 10, py::arg("gaps") = false, py::arg("filter") = false, py::arg("lam") = 10.0,
          py::arg("hard") = false, py::arg("keep") = 0, py::arg("snap") = 3.0, py::arg("unmapped") = "count",
          py::arg("confidence_adapt") = py::none(), py::arg("cache") = py::none(),
          kEvaluateDoc);
}

}  // namespace catf::python
