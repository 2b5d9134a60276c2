
#include "data_flags.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "catf/dataset/stats.h"
#include "catf/dataset/town.h"
#include "catf/feasibility/feasibility.h"
#include "catf/feasibility/interpret.h"
#include "cmd_feasibility_common.h"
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

std::vector<TownSource> make_towns(const Args& args, std::string& description) {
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
  description = "synthetic towns seed " + std::to_string(town.seed) + ".." + std::to_string(town.seed + towns - 1) +
                ", " + std::to_string(size) + "x" + std::to_string(size) + ", " + std::to_string(town.duration_s) +
                " s, " + std::to_string(town.vehicles) + " vehicles";
  std::vector<TownSource> out;
  for (long k = 0; k < towns; ++k) {
    dataset::TownOptions o = town;
    o.seed = town.seed + static_cast<std::uint64_t>(k);
    dataset::Town t = dataset::generate_town(o);
    TownSource s;
    s.name = "town_seed" + std::to_string(o.seed);
    s.index = std::make_unique<map::GridIndex>(map::GridIndex::build(t.map));
    s.map = std::move(t.map);
    s.recordings.push_back(std::move(t.tracks));
    out.push_back(std::move(s));
  }
  return out;
}

std::vector<predictor::RecordingFile> recording_files(const Args& args) {
  std::vector<predictor::RecordingFile> files;
  for (const std::string& manifest : args.all("--data")) {
    std::vector<predictor::RecordingFile> listed = predictor::read_manifest(manifest);
    files.insert(files.end(), listed.begin(), listed.end());
  }
  const std::vector<std::string>& maps = args.all("--map");
  const std::vector<std::string>& tracks = args.all("--tracks");
  if (maps.size() != tracks.size())
    throw UsageError("give --map and --tracks in pairs (" + std::to_string(maps.size()) + " --map, " +
                     std::to_string(tracks.size()) + " --tracks)");
  for (std::size_t i = 0; i < maps.size(); ++i) files.push_back({maps[i], tracks[i], tracks[i]});
  return files;
}

}  // namespace

std::string cache_dir(const Args& args) {
  if (args.has("--no-cache")) {
    if (args.has("--cache")) throw UsageError("give at most one of --cache and --no-cache");
    return "";
  }
  if (args.has("--cache")) return args.get("--cache");
  if (const char* d = std::getenv("CATF_CACHE_DIR"); d && *d) return d;
  if (const char* d = std::getenv("XDG_CACHE_HOME"); d && *d) return std::string(d) + "/catf";
  if (const char* d = std::getenv("HOME"); d && *d) return std::string(d) + "/.cache/catf";
  return "";
}

LoadedData load_data(const Args& args, const predictor::FeatureSpec& spec) {
  LoadedData data;
  data.spec = spec;
  const long stride = args.integer("--stride", 10);
  if (stride < 1) throw UsageError("--stride must be at least 1");
  const long split_seed = args.integer("--split-seed", 0);
  if (split_seed < 0) throw UsageError("--split-seed must be >= 0");
  std::vector<predictor::RecordingFile> files = recording_files(args);
  if (files.empty()) {
    for (const char* f : {"--tracks-format", "--cache", "--no-cache"})
      if (args.has(f)) throw UsageError(std::string(f) + " applies to recordings (--data or --map/--tracks)");
    data.towns = make_towns(args, data.description);
    data.town_options.stride = static_cast<int>(stride);
    data.town_options.types = split_names(args.get("--types", ""));
    data.town_options.split.seed = static_cast<std::uint64_t>(split_seed);
    return data;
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
  for (const std::string& m : args.all("--data"))
    data.description += (data.description.empty() ? "" : "; ") + std::string("manifest ") + m;
  for (const std::string& m : args.all("--map"))
    data.description += (data.description.empty() ? "" : "; ") + std::string("map ") + m;
  data.description += ", " + std::to_string(files.size()) + " recording file" + (files.size() == 1 ? "" : "s");
  data.corpus = std::make_unique<predictor::Corpus>(std::move(files), spec, std::move(o));
  return data;
}

predictor::Features LoadedData::features(dataset::Split split, std::size_t max_samples,
                                         std::vector<std::size_t>* visits) {
  if (corpus) return corpus->features(split, max_samples, visits);
  if (visits) visits->clear();
  std::vector<predictor::DataSource> refs;
  for (const TownSource& t : towns) refs.push_back({t.name, &t.map, t.index.get(), &t.recordings});
  predictor::DataOptions o = town_options;
  o.max_samples = max_samples;
  return predictor::split_features(refs, spec, split, o);
}

std::int64_t LoadedData::longest_track() const {
  if (corpus) return corpus->longest_track();
  std::int64_t best = 0;
  for (const TownSource& t : towns) best = std::max(best, dataset::longest_observed_run(t.recordings));
  return best;
}

void LoadedData::no_samples(const std::string& split) const {
  const int needs = spec.history + 1 + spec.future;
  throw predictor::PredictorError("the " + split + " split has no samples: a sample needs " + std::to_string(needs) +
                                  " consecutive frames of one agent (" + std::to_string(spec.history) +
                                  " of history, the present, " + std::to_string(spec.future) +
                                  " of future); the longest track has " + std::to_string(longest_track()) +
                                  (split == "all" ? "" : "; --split all takes every sample") +
                                  "; --history and --future shorten what a sample needs");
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

std::vector<const map::GridIndex*> LoadedData::indexes() const {
  std::vector<const map::GridIndex*> out;
  if (corpus)
    for (const predictor::CorpusMap& m : corpus->maps()) out.push_back(m.index.get());
  for (const TownSource& t : towns) out.push_back(t.index.get());
  return out;
}

std::vector<std::unique_ptr<feasibility::SignedDistanceField>> LoadedData::sdfs(bool free_outside_map) const {
  std::vector<std::unique_ptr<feasibility::SignedDistanceField>> out;
  for (const map::GridIndex* index : indexes())
    out.push_back(std::make_unique<feasibility::SignedDistanceField>(predictor::build_sdf(*index, 0.0, 0, free_outside_map)));
  return out;
}

std::string model_path(const std::string& name) {
  std::error_code ec;
  if (name.find('/') != std::string::npos || std::filesystem::exists(name, ec)) return name;
  try {
    return predictor::bundled_model_path(name);  // a bare name: a bundled model
  } catch (const predictor::PredictorError& e) {
    throw UsageError(std::string("no model '") + name + "': not a file, and " + e.what());
  }
}

dataset::Split split_flag(const Args& args, const std::string& fallback) {
  const std::string name = args.get("--split", fallback);
  if (name == "test") return dataset::Split::Test;
  if (name == "val") return dataset::Split::Val;
  if (name == "train") return dataset::Split::Train;
  if (name == "all") return dataset::Split::None;
  throw UsageError("--split must be test, val, train or all, got '" + name + "'");
}

predictor::Predictor load_model_flag(const Args& args) {
  const std::string name = args.get("--model", predictor::kDefaultModel);
  return name == "cv" ? predictor::Predictor::constant_velocity() : predictor::Predictor::load(model_path(name));
}

Evaluated evaluate_features(const predictor::Predictor& model, const predictor::Features& features,
                            const std::vector<const map::GridIndex*>& indexes, const feasibility::FilterOptions* filter,
                            const feasibility::CheckOptions& checks) {
  Evaluated out;
  const auto start = std::chrono::steady_clock::now();
  // The first H steps of each hypothesis, H the features' horizon (--future may shorten it).
  out.predictions = feasibility::first_steps(predictor::to_predictions(model.predict(features)),
                                             static_cast<std::size_t>(features.spec.future));
  out.predict_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  out.truth = predictor::to_ground_truth(features);
  out.samples = features.count;
  // One agent appears in many samples: key each sample by its frame too, so they match one to one.
  // A benchmark case's agent is sampled once, at frame 10: its key is the case's scene, as a
  // submission names it (so catf metrics matches a submission to this truth).
  for (std::size_t i = 0; i < features.count; ++i) {
    const std::string& scene = features.scene_id[i];
    const bool is_case = features.frame_id[i] == feasibility::kCasePresentFrame && !feasibility::case_of_scene(scene).empty();
    const std::string key = is_case ? scene.substr(scene.rfind('/') + 1) : scene + "@" + std::to_string(features.frame_id[i]);
    out.predictions.agents[i].scene_id = key;
    out.truth.agents[i].scene_id = key;
  }
  std::vector<std::uint16_t> agent_map = features.map_id;
  agent_map.resize(features.count, 0);
  const std::vector<std::uint8_t> flags = feasibility::check_waypoints(indexes, agent_map, out.predictions, checks);
  out.before = feasibility::evaluate(flags, out.predictions, out.truth, {1, 3, 6}, checks.unmapped);
  out.after = out.before;
  // The samples' states at t and own places, for the filter and the kinematic rates; no
  // stationary agents (the features hold 1 s of history, not the 10 s that makes a stopped car
  // an obstacle).
  const std::vector<feasibility::AgentAtT> agents_at_t = predictor::agents_at_t(features);
  if (filter) {
    feasibility::FilterContext context;
    context.maps = indexes;
    context.agent_map = agent_map;
    context.agents = agents_at_t;
    out.predictions = feasibility::filter_with_checks(out.predictions, flags, context, *filter);
    const std::vector<std::uint8_t> after = feasibility::check_waypoints(indexes, agent_map, out.predictions, checks);
    out.after = feasibility::evaluate(after, out.predictions, out.truth, {1, 3, 6}, checks.unmapped);
  }
  out.agents = predictor::agent_metrics(features, out.predictions, indexes);
  {
    const std::vector<std::uint8_t> none(out.predictions.waypoints.size(), 0);  // the road is evaluate's
    const std::vector<std::uint8_t> h =
        feasibility::check_hypotheses(out.predictions, none, agents_at_t, {}, {});
    out.kinematics = feasibility::feasibility_report(out.predictions, none, h, {1, 3, 6});
  }
  std::vector<std::vector<map::Point>> at_t(indexes.size());  // the samples' positions, by map
  for (std::size_t i = 0; i < features.count; ++i)
    if (agent_map[i] < indexes.size()) at_t[agent_map[i]].push_back({features.pose[3 * i], features.pose[3 * i + 1]});
  for (std::size_t m = 0; m < indexes.size(); ++m)
    if (indexes[m] && !at_t[m].empty()) out.plausible += feasibility::plausibility(*indexes[m], at_t[m]);
  return out;
}

void metrics_json(json::Writer& out, const Evaluated& e) {
  feasibility::evaluation_json(out, e.after, e.samples);
  const std::pair<const char*, const predictor::GroupMetrics*> groups[] = {
      {"moving", &e.agents.moving}, {"parked", &e.agents.parked}, {"parked_off_map", &e.agents.parked_off_map},
      {"moving_off_map", &e.agents.moving_off_map}};
  for (const auto& [name, g] : groups) {
    const std::string n = name;
    out.field(n + "_samples", g->samples);
    const std::pair<const char*, double> values[] = {
        {"minADE_1", g->min_ade_1}, {"minADE_6", g->min_ade_6}, {"minFDE_1", g->min_fde_1}, {"minFDE_6", g->min_fde_6},
        {"offroad_rate_3", g->offroad_rate_3}, {"stay_rate", g->stay_rate}, {"drift_m", g->drift_m}};
    for (const auto& [key, v] : values) out.field(n + "_" + key, v);
  }
  out.field("confidence_ece", e.agents.confidence_ece).key("confidence_reliability").begin_array();
  for (const predictor::ReliabilityBin& r : e.agents.reliability)
    out.begin_object().field("samples", r.samples).field("confidence", r.confidence).field("closest", r.closest).end_object();
  out.end_array();
  for (const feasibility::FeasibilityRate& r : e.kinematics.rates)
    out.field("kinematic_rate_" + std::to_string(r.k), r.kinematic_rate);
  feasibility::plausibility_json(out, e.plausible);
}

}  // namespace catf::cli

