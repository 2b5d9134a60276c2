#include "data_flags.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "catf/common/json.h"
#include "catf/dataset/error.h"
#include "catf/dataset/split.h"
#include "catf/dataset/town.h"
#include "map_source.h"
#include "tracks_flag.h"

namespace catf::cli {

int set_threads_flag(const Args& args) {
  const long threads = args.integer("--threads", 0);
  if (threads < 0 || threads > 256) throw UsageError("--threads must be 0 (auto) to 256, got " + std::to_string(threads));
  return predictor::set_threads(static_cast<int>(threads));
}

namespace {

std::set<std::string> split_names(const std::string& text) {
  std::set<std::string> out;
  std::istringstream in(text);
  for (std::string item; std::getline(in, item, ',');)
    if (!item.empty()) out.insert(item);
  return out;
}

// --towns, --town-seed, --town-duration, --town-size, --town-vehicles, --stride, --types and
// --split-seed: synthetic towns.
std::unique_ptr<predictor::SampleSource> town_flags(const Args& args, const predictor::FeatureSpec& spec,
                                                    const predictor::DataOptions& sampling) {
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
  return predictor::town_samples(town, static_cast<int>(towns), spec, sampling);
}

// The recordings of --data and the --map/--tracks pairs, and what they are into `label`.
std::vector<predictor::RecordingFile> recording_files(const Args& args, std::string& label) {
  std::vector<predictor::RecordingFile> files = predictor::read_manifests(args.all("--data"), label);
  const std::vector<std::string>& maps = args.all("--map");
  const std::vector<std::string>& tracks = args.all("--tracks");
  if (maps.size() != tracks.size())
    throw UsageError("give --map and --tracks in pairs (" + std::to_string(maps.size()) + " --map, " +
                     std::to_string(tracks.size()) + " --tracks)");
  for (std::size_t i = 0; i < maps.size(); ++i) {
    files.push_back({maps[i], tracks[i], tracks[i]});
    label += (label.empty() ? "" : "; ") + std::string("map ") + maps[i];
  }
  return files;
}

}  // namespace

std::string cache_dir(const Args& args) {
  if (args.has("--no-cache")) {
    if (args.has("--cache")) throw UsageError("give at most one of --cache and --no-cache");
    return "";
  }
  return args.has("--cache") ? args.get("--cache") : predictor::default_cache_dir();
}

std::unique_ptr<predictor::SampleSource> load_data(const Args& args, const predictor::FeatureSpec& spec) {
  const long stride = args.integer("--stride", 10);
  if (stride < 1) throw UsageError("--stride must be at least 1");
  const long split_seed = args.integer("--split-seed", 0);
  if (split_seed < 0) throw UsageError("--split-seed must be >= 0");
  std::string label;
  std::vector<predictor::RecordingFile> files = recording_files(args, label);
  if (files.empty()) {
    for (const char* f : {"--tracks-format", "--cache", "--no-cache"})
      if (args.has(f)) throw UsageError(std::string(f) + " applies to recordings (--data or --map/--tracks)");
    predictor::DataOptions sampling;
    sampling.stride = static_cast<int>(stride);
    sampling.types = split_names(args.get("--types", ""));
    sampling.split.seed = static_cast<std::uint64_t>(split_seed);
    return town_flags(args, spec, sampling);
  }
  for (const char* f : {"--towns", "--town-seed", "--town-duration", "--town-size", "--town-vehicles"})
    if (args.has(f)) throw UsageError(std::string(f) + " is for synthetic towns, not with --data or --map/--tracks");
  predictor::CorpusOptions o;
  o.map_options = load_options(args);
  o.track_format = tracks_format_flag(args);
  o.stride = static_cast<int>(stride);
  o.types = split_names(args.get("--types", ""));
  o.split.seed = static_cast<std::uint64_t>(split_seed);
  o.cache_dir = cache_dir(args);
  o.warn = [](const std::string& w) { std::fprintf(stderr, "warning: %s\n", w.c_str()); };
  if (args.has("--progress")) o.progress = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
  o.label = std::move(label);
  return std::make_unique<predictor::Corpus>(std::move(files), spec, std::move(o));
}

int seconds_flag(const Args& args, const std::string& flag, int fallback, double dt) {
  if (!args.has(flag)) return fallback;
  const double s = args.number(flag, 0.0);
  const long frames = std::lround(s / dt);
  if (!(s > 0.0) || frames < 1 || frames > 1000 || std::fabs(frames * dt - s) > 1e-6)
    throw UsageError(flag + " wants seconds, a positive multiple of " + json::number(dt) + " s up to " +
                     json::number(1000 * dt) + ", got '" + args.get(flag) + "'");
  return static_cast<int>(frames);
}

std::string model_path(const std::string& name) {
  try {
    return predictor::model_path(name);
  } catch (const predictor::PredictorError& e) {
    throw UsageError(e.what());
  }
}

dataset::Split split_flag(const Args& args, const std::string& fallback) {
  try {
    return dataset::parse_split_or_all(args.get("--split", fallback));
  } catch (const dataset::DataError& e) {
    throw UsageError(std::string("--") + e.what());
  }
}

predictor::Predictor load_model_flag(const Args& args) {
  const std::string name = args.get("--model", predictor::kDefaultModel);
  return name == "cv" ? predictor::Predictor::constant_velocity() : predictor::Predictor::load(model_path(name));
}

}  // namespace catf::cli

