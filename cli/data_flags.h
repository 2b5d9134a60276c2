// The data a predictor command reads: recordings on maps (--data MANIFEST and/or repeated
// --map M --tracks T pairs, read through predictor::Corpus with its feature cache), or synthetic
// towns generated from a seed (the default). Shared by train and eval.
#pragma once


#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "args.h"
#include "catf/dataset/tracks.h"
#include "catf/feasibility/filter.h"
#include "catf/feasibility/losses.h"
#include "catf/feasibility/metrics.h"
#include "catf/feasibility/plausibility.h"
#include "catf/predictor/agent_metrics.h"
#include "catf/map/drivable_map.h"
#include "catf/map/grid_index.h"
#include "catf/predictor/corpus.h"
#include "catf/predictor/data.h"
#include "catf/predictor/predictor.h"

namespace catf::cli {

// --threads of the commands that run a network: libtorch's threads for the process (0: auto, see
// predictor::set_threads), the number set. UsageError outside 0..256, before libgomp would try.
int set_threads_flag(const Args& args);

// --tracks-format, --cache, --town-seed, --town-duration, --town-size, --towns,
// --town-vehicles, --stride, --types, --split-seed; switches --no-cache; --map and --tracks may
// repeat (kRecordingFlags), and so may --data.
inline const std::set<std::string> kDataFlags = {"--tracks-format", "--cache", "--town-seed",
                                                 "--town-duration", "--town-size", "--towns", "--town-vehicles",
                                                 "--stride", "--types", "--split-seed"};
inline const std::set<std::string> kDataSwitches = {"--no-cache", "--progress"};
inline const std::map<std::string, int> kRecordingFlags = {{"--data", 1}, {"--map", 1}, {"--tracks", 1}};

// A synthetic town, owned here.
struct TownSource {
  std::string name;
  map::DrivableMap map;
  std::unique_ptr<map::GridIndex> index;
  std::vector<dataset::Recording> recordings;
};

class LoadedData {
 public:
  std::string description;  // for logs and model files
  std::unique_ptr<predictor::Corpus> corpus;  // recordings on maps, or
  std::vector<TownSource> towns;              // synthetic towns

  // The features of a split (Split::None: every sample); map ids index indexes(). `visits`:
  // Corpus::features's (weights); synthetic towns leave it empty.
  predictor::Features features(dataset::Split split, std::size_t max_samples = 0,
                               std::vector<std::size_t>* visits = nullptr);
  std::vector<const map::GridIndex*> indexes() const;
  // The off-road loss's fields, one per map; free_outside_map: none beyond each map's extent.
  std::vector<std::unique_ptr<feasibility::SignedDistanceField>> sdfs(bool free_outside_map) const;
  // The most consecutive frames any track read so far is observed in.
  std::int64_t longest_track() const;
  // The error for a split without samples: what a sample needs, what the data has.
  [[noreturn]] void no_samples(const std::string& split) const;

  predictor::FeatureSpec spec;
  predictor::DataOptions town_options;  // sampling of the towns
};

// --data and/or --map/--tracks pairs (same count of each), or neither: then --towns synthetic
// towns (default 1) from --town-seed (default 1). Features are of `spec`.
LoadedData load_data(const Args& args, const predictor::FeatureSpec& spec);

// The cache directory: --cache DIR, else $CATF_CACHE_DIR, else $XDG_CACHE_HOME/catf, else
// ~/.cache/catf; empty with --no-cache.
std::string cache_dir(const Args& args);

// A model file's path: NAME as a path when it names a file (or has a '/'), else the bundled
// model NAME (predictor::bundled_model_path).
std::string model_path(const std::string& name);
// --model MODEL|NAME|cv, or the default model.
predictor::Predictor load_model_flag(const Args& args);

// --split test|val|train|all (all: Split::None), `fallback` when absent.
dataset::Split split_flag(const Args& args, const std::string& fallback);

// --history S and --future S (seconds) as frames at the model's 10 Hz; `fallback` when absent.
int seconds_flag(const Args& args, const std::string& flag, int fallback, double dt);

// One model's predictions over features, evaluated (K = 1, 3, 6) before and after the filter
// (after == before without a filter), each agent on its own map.
struct Evaluated {
  std::size_t samples = 0;
  feasibility::Predictions predictions;  // filtered when a filter was given
  feasibility::GroundTruth truth;
  feasibility::Evaluation before, after;
  double predict_s = 0.0;
  // Moving, parked and parked-off-map samples (predictor/agent_metrics.h), after the filter.
  predictor::AgentMetrics agents;
  // The samples' positions at t against their maps (feasibility/plausibility.h).
  feasibility::Plausibility plausible;
  // The fraction of the K = 1, 3, 6 most confident hypotheses (after the filter) that break a
  // kinematic limit, from each sample's state at t (predictor::agents_at_t).
  feasibility::FeasibilityReport kinematics;
};
Evaluated evaluate_features(const predictor::Predictor& model, const predictor::Features& features,
                            const std::vector<const map::GridIndex*>& indexes, const feasibility::FilterOptions* filter,
                            const feasibility::CheckOptions& checks = {});
// Written into the object open in `out`: "samples":..,"minADE_1":..,..,"offroad_rate_6":..,
// "outside_map_rate":..,"nll":.. (feasibility::evaluation_json of the metrics after the filter), then
// the groups' metrics: "{moving,parked,parked_off_map,moving_off_map}_{samples,minADE_1,minADE_6,
// minFDE_1,minFDE_6,offroad_rate_3,stay_rate,drift_m}" (parked_stay_rate, parked_drift_m,
// moving_minADE_1, ...), "confidence_ece", "confidence_reliability", "kinematic_rate_K" and the
// plausibility's two shares.
void metrics_json(json::Writer& out, const Evaluated& e);

}  // namespace catf::cli

