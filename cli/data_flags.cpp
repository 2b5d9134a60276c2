#ifdef CATF_HAVE_PREDICTOR

#include "data_flags.h"

#include <chrono>

#include "catf/feasibility/feasibility.h"
#include "cmd_feasibility_common.h"
#include "catf/dataset/readers.h"
#include "catf/dataset/town.h"
#include "catf/map/error.h"
#include "map_source.h"
#include "tracks_flag.h"

namespace catf::cli {

std::vector<predictor::DataSource> LoadedData::refs() const {
  std::vector<predictor::DataSource> out;
  for (const LoadedSource& s : sources) out.push_back({s.name, s.map ? &*s.map : nullptr, s.index.get(), &s.recordings});
  return out;
}

LoadedData load_data(const Args& args) {
  if (args.has("--map") != args.has("--tracks")) throw UsageError("give both --map and --tracks, or neither (synthetic town)");
  LoadedData data;
  if (args.has("--map")) {
    OpenedMap opened = open_map(args);
    LoadedSource s;
    s.name = args.get("--map");
    s.map = std::move(opened.map);
    s.index = std::make_unique<map::GridIndex>(std::move(opened.index));
    s.recordings = read_tracks_flag(args, s.index.get());
    data.description = "map " + args.get("--map") + ", tracks " + args.get("--tracks");
    data.sources.push_back(std::move(s));
    return data;
  }
  const long towns = args.integer("--towns", 1);
  if (towns < 1 || towns > 64) throw UsageError("--towns must be 1..64");
  dataset::TownOptions town;
  const long seed = args.integer("--town-seed", 1);
  if (seed < 0) throw UsageError("--town-seed must be >= 0");
  town.seed = static_cast<std::uint64_t>(seed);
  town.duration_s = args.number("--town-duration", town.duration_s);
  if (!(town.duration_s > 0.0) || town.duration_s > 36000.0) throw UsageError("--town-duration must be in (0, 36000] s");
  const long size = args.integer("--town-size", town.columns);
  if (size < 1 || size > 32) throw UsageError("--town-size must be 1..32");
  town.columns = town.rows = static_cast<int>(size);
  const long vehicles = args.integer("--town-vehicles", town.vehicles);
  if (vehicles < 1 || vehicles > 100000) throw UsageError("--town-vehicles must be 1..100000");
  town.vehicles = static_cast<int>(vehicles);
  data.description = "synthetic towns seed " + std::to_string(town.seed) + ".." + std::to_string(town.seed + towns - 1) +
                     ", " + std::to_string(size) + "x" + std::to_string(size) + ", " + std::to_string(town.duration_s) +
                     " s, " + std::to_string(town.vehicles) + " vehicles";
  for (long k = 0; k < towns; ++k) {
    dataset::TownOptions o = town;
    o.seed = town.seed + static_cast<std::uint64_t>(k);
    dataset::Town t = dataset::generate_town(o);
    LoadedSource s;
    s.name = "town_seed" + std::to_string(o.seed);
    s.index = std::make_unique<map::GridIndex>(map::GridIndex::build(t.map));
    s.map = std::move(t.map);
    s.recordings.push_back(std::move(t.tracks));
    data.sources.push_back(std::move(s));
  }
  return data;
}

predictor::Predictor load_model_flag(const Args& args) {
  const std::string name = args.has("--model") ? args.get("--model") : bundled(kDefaultModel);
  return name == "cv" ? predictor::Predictor::constant_velocity() : predictor::Predictor::load(name);
}

Evaluated evaluate_split(const predictor::Predictor& model, const LoadedSource& source, dataset::Split split,
                         const predictor::DataOptions& data_options, const feasibility::FilterOptions* filter,
                         const feasibility::CheckOptions& checks) {
  Evaluated out;
  const predictor::FeatureSpec spec = predictor::FeatureSpec::of(model.config(), true);
  const std::vector<predictor::DataSource> refs = {
      {source.name, source.map ? &*source.map : nullptr, source.index.get(), &source.recordings}};
  const predictor::Features features = predictor::split_features(refs, spec, split, data_options);
  if (features.count == 0) throw predictor::PredictorError("the split has no samples (is the data long enough?)");
  const auto start = std::chrono::steady_clock::now();
  out.predictions = predictor::to_predictions(model.predict(features));
  out.predict_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  out.truth = predictor::to_ground_truth(features);
  out.samples = features.count;
  // One agent appears in many samples: key each sample by its frame too, so they match one to one.
  for (std::size_t i = 0; i < features.count; ++i) {
    const std::string key = features.scene_id[i] + "@" + std::to_string(features.frame_id[i]);
    out.predictions.agents[i].scene_id = key;
    out.truth.agents[i].scene_id = key;
  }
  out.before = feasibility::evaluate(*source.index, out.predictions, out.truth, {1, 3, 6}, checks);
  out.after = out.before;
  if (filter) {
    const std::vector<std::uint8_t> flags = feasibility::check_waypoints(*source.index, out.predictions);
    out.predictions = feasibility::filter_predictions(out.predictions, flags, *filter);
    out.after = feasibility::evaluate(*source.index, out.predictions, out.truth, {1, 3, 6}, checks);
  }
  return out;
}

std::string metrics_json(const feasibility::Evaluation& e, std::size_t samples) {
  std::string out = "\"samples\":" + std::to_string(samples);
  for (const char* what : {"minADE", "minFDE"})
    for (const feasibility::MetricsAtK& m : e.at_k)
      out += std::string(",\"") + what + "_" + std::to_string(m.displacement.k) + "\":" +
             json_number(what[3] == 'A' ? m.displacement.min_ade : m.displacement.min_fde);
  for (const feasibility::MetricsAtK& m : e.at_k)
    out += ",\"offroad_rate_" + std::to_string(m.displacement.k) + "\":" + json_number(m.offroad.rate);
  // Outside the map's extent: per K, and without a suffix for the largest K (all hypotheses).
  for (const feasibility::MetricsAtK& m : e.at_k)
    out += ",\"outside_map_rate_" + std::to_string(m.displacement.k) + "\":" + json_number(m.offroad.outside_map_rate);
  if (!e.at_k.empty()) out += ",\"outside_map_rate\":" + json_number(e.at_k.back().offroad.outside_map_rate);
  return out + ",\"nll\":" + json_number(e.neg_multi_log_likelihood);
}

}  // namespace catf::cli

#endif  // CATF_HAVE_PREDICTOR
