// The data a predictor command reads: a map with its tracks (--map, --tracks), or a synthetic
// town generated from a seed (the default). Shared by train, eval and demo.
#pragma once

#ifdef CATF_HAVE_PREDICTOR

#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "args.h"
#include "catf/dataset/tracks.h"
#include "catf/feasibility/losses.h"
#include "catf/map/drivable_map.h"
#include "catf/map/grid_index.h"
#include "catf/feasibility/filter.h"
#include "catf/feasibility/metrics.h"
#include "catf/predictor/data.h"
#include "catf/predictor/predictor.h"

namespace catf::cli {

// --tracks, --tracks-format, --town-seed, --town-duration, --town-size, --towns, --town-vehicles.
inline const std::set<std::string> kDataFlags = {"--tracks", "--tracks-format", "--town-seed", "--town-duration",
                                                 "--town-size", "--towns", "--town-vehicles"};

// One map with its recordings, owned here.
struct LoadedSource {
  std::string name;
  std::optional<map::DrivableMap> map;
  std::unique_ptr<map::GridIndex> index;
  std::vector<dataset::Recording> recordings;
  std::unique_ptr<feasibility::SignedDistanceField> sdf;  // filled by train when it needs one
};

struct LoadedData {
  std::vector<LoadedSource> sources;
  std::string description;  // for logs and model files
  // The sources as the predictor part reads them (pointers into `sources`).
  std::vector<predictor::DataSource> refs() const;
};

// --map and --tracks together, or neither: then --towns synthetic towns (default 1) from
// --town-seed (default 1) of the dataset part's default size, duration and traffic.
LoadedData load_data(const Args& args);

// The default model: bundled under data/.
inline const char* kDefaultModel = "models/catf_cpu.catf";
// --model MODEL|cv, or the default model.
predictor::Predictor load_model_flag(const Args& args);

// One model's predictions over a split of one source, evaluated (K = 1, 3, 6) before and after
// the filter (after == before without a filter).
struct Evaluated {
  std::size_t samples = 0;
  feasibility::Predictions predictions;  // filtered when a filter was given
  feasibility::GroundTruth truth;
  feasibility::Evaluation before, after;
  double predict_s = 0.0;
};
Evaluated evaluate_split(const predictor::Predictor& model, const LoadedSource& source, dataset::Split split,
                         const predictor::DataOptions& data_options, const feasibility::FilterOptions* filter,
                         const feasibility::CheckOptions& checks = {});
// "samples":..,"minADE_1":..,..,"offroad_rate_6":..,"outside_map_rate":..,"nll":.. (no braces).
std::string metrics_json(const feasibility::Evaluation& e, std::size_t samples);

}  // namespace catf::cli

#endif  // CATF_HAVE_PREDICTOR
