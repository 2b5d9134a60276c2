// The latency a planner sees: one predict call (the agents of one frame: features from the
// tracks, raster included, then the network) timed call by call, 200 calls after a warm-up, for
// real scenes of about 20 and about 100 agents, on 1 and 2 threads. One JSON line per scene and
// thread count with p50, p90, p99 and max (ms) and the page faults per call, then one comparing
// each scene's 2-thread p50 with its 1-thread p50 (the reference, same run).
//
//   latency_bench [--model PATH|cv] [--calls 200] [--warmup 20] [--threads 1,2]
//                 [--scene NAME=MAP,TRACKS,FRAME_ID]... [--write-scenes DIR] [--no-tune]
//
// Default scenes (../shared/data): roundabout, DR_USA_Roundabout_FT recording 041 at frame 722
// (21 agents); crowded, Waymo scene 00069-of-01000_123 (68 agents at frame 51, the busiest real
// frame in ../shared) with a copy of every other track 3 s later (new ids), so that its frame has
// about 100 agents. --write-scenes writes each scene's tracks as INTERACTION CSV and a line
// "NAME MAP TRACKS FRAME_ID" per scene to DIR/scenes.txt (bench/python_latency.py times the same
// scenes). --no-tune leaves glibc's allocator as it is (predictor::tune_allocator not called).
// Exits 77 (skipped) when the default scenes' files are not there.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "catf/dataset/readers.h"
#include "catf/map/grid_index.h"
#include "catf/map/load.h"
#include "catf/predictor/features.h"
#include "catf/predictor/predictor.h"
#include "support/latency.h"
#include "support/page_faults.h"

namespace {

namespace cp = catf::predictor;
namespace fs = std::filesystem;

const std::string kShared = CATF_SHARED_DATA;

struct SceneFiles {
  std::string name, map, tracks;
  std::int64_t frame_id = 0;
  std::int64_t shift = 0;  // > 0: add a copy of the tracks this many frames later (new ids)
};

std::vector<SceneFiles> default_scenes() {
  const std::string i = kShared + "/interaction/", w = kShared + "/waymo/";
  return {{"roundabout", i + "maps/DR_USA_Roundabout_FT.osm",
           i + "recorded_trackfiles/DR_USA_Roundabout_FT/vehicle_tracks_041.csv.gz", 722, 0},
          {"crowded", w + "map_tfrecord-00069-of-01000_123.geojson.gz", w + "tracks_tfrecord-00069-of-01000_123.csv.gz",
           51, 30}};
}

// The recording with a copy of every other track `shift` frames earlier in its own time (so that
// the copy's agents at t are the originals' at t + shift), ids prefixed "copy-".
catf::dataset::Recording with_time_shifted_copy(catf::dataset::Recording rec, std::int64_t shift) {
  const std::size_t n = rec.tracks.size();
  for (std::size_t k = 0; k < n; k += 2) {
    catf::dataset::Track t = rec.tracks[k];
    t.id = "copy-" + t.id;
    t.first_frame -= shift;
    if (t.first_frame < 0) {  // drop the states before the recording's first frame
      const std::size_t cut = static_cast<std::size_t>(-t.first_frame);
      if (cut >= t.states.size()) continue;
      t.states.erase(t.states.begin(), t.states.begin() + static_cast<std::ptrdiff_t>(cut));
      t.present.erase(t.present.begin(), t.present.begin() + static_cast<std::ptrdiff_t>(cut));
      t.first_frame = 0;
    }
    rec.tracks.push_back(std::move(t));
  }
  rec.index_frames();
  return rec;
}

struct Scene {
  SceneFiles files;
  catf::map::DrivableMap map;
  std::unique_ptr<catf::map::GridIndex> index;
  std::vector<catf::dataset::Recording> recordings;
  std::int64_t frame = 0;  // index in recordings[0]
};

Scene load_scene(const SceneFiles& f) {
  Scene s;
  s.files = f;
  s.map = catf::map::load_map(f.map);
  s.index = std::make_unique<catf::map::GridIndex>(catf::map::GridIndex::build(s.map));
  s.recordings = catf::dataset::read_tracks(f.tracks);
  if (f.shift > 0) s.recordings[0] = with_time_shifted_copy(std::move(s.recordings[0]), f.shift);
  s.frame = f.frame_id - s.recordings[0].first_frame_id;
  if (s.frame < 0 || s.frame >= s.recordings[0].frame_count)
    throw std::runtime_error(f.tracks + ": frame " + std::to_string(f.frame_id) + " is outside the recording");
  return s;
}

// One planner tick: the frame's agents, their features, the forecasts.
std::size_t tick(const cp::Predictor& model, const Scene& s, const cp::MapContext& context, unsigned threads) {
  const auto refs = cp::agents_at_frame(s.recordings[0], 0, s.frame, model.feature_spec());
  cp::Features features(model.feature_spec());
  cp::append_features(features, s.recordings, refs, context, 0, threads);
  return model.predict(features).size();
}

void run(const cp::Predictor& model, const Scene& s, int threads, int calls, int warmup, bool tuned, double* p50) {
  cp::set_threads(threads);
  const auto t0 = std::chrono::steady_clock::now();
  const cp::MapContext context(&s.map, *s.index, model.feature_spec());
  const double context_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::size_t agents = 0;
  for (int c = 0; c < warmup; ++c) agents = tick(model, s, context, static_cast<unsigned>(threads));
  std::vector<double> ms;
  const double faults = catf::bench::page_faults();
  for (int c = 0; c < calls; ++c) {
    const auto a = std::chrono::steady_clock::now();
    tick(model, s, context, static_cast<unsigned>(threads));
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count());
  }
  const double faults_per_call = (catf::bench::page_faults() - faults) / calls;
  const catf::bench::Percentiles p = catf::bench::percentiles(ms);
  *p50 = p.p50;
  std::printf("{\"bench\":\"latency\",\"language\":\"c++\",\"scene\":\"%s\",\"agents\":%zu,\"threads\":%d,"
              "\"calls\":%d,\"warmup\":%d,\"allocator_tuned\":%s,\"p50_ms\":%.3f,\"p90_ms\":%.3f,\"p99_ms\":%.3f,"
              "\"max_ms\":%.3f,\"page_faults_per_call\":%.1f,\"map_context_ms\":%.1f,\"model\":\"%s\"}\n",
              s.files.name.c_str(), agents, threads, calls, warmup, tuned ? "true" : "false", p.p50, p.p90, p.p99,
              p.max, faults_per_call, context_ms, model.info().path.c_str());
  std::fflush(stdout);
}

void write_scenes(const std::vector<Scene>& scenes, const fs::path& dir) {
  fs::create_directories(dir);
  std::ofstream list(dir / "scenes.txt");
  for (const Scene& s : scenes) {
    const fs::path tracks = dir / (s.files.name + ".csv");
    catf::dataset::write_interaction_csv(tracks.string(), s.recordings[0]);
    list << s.files.name << ' ' << fs::absolute(s.files.map).string() << ' ' << tracks.string() << ' '
         << s.files.frame_id << '\n';
  }
}

[[noreturn]] void usage(const std::string& why) {
  std::fprintf(stderr, "latency_bench: %s\nusage: latency_bench [--model PATH|cv] [--calls N] [--warmup N] "
                       "[--threads 1,2] [--scene NAME=MAP,TRACKS,FRAME_ID]... [--write-scenes DIR] [--no-tune]\n",
               why.c_str());
  std::exit(2);
}

SceneFiles parse_scene(const std::string& v) {
  const std::size_t eq = v.find('='), c1 = v.find(',', eq), c2 = v.find(',', c1 + 1);
  if (eq == std::string::npos || c1 == std::string::npos || c2 == std::string::npos)
    usage("--scene wants NAME=MAP,TRACKS,FRAME_ID, got '" + v + "'");
  return {v.substr(0, eq), v.substr(eq + 1, c1 - eq - 1), v.substr(c1 + 1, c2 - c1 - 1),
          std::atoll(v.c_str() + c2 + 1), 0};
}

}  // namespace

int main(int argc, char** argv) {
  std::string model_path, write_dir;
  int calls = 200, warmup = 20;
  bool tune = true;
  std::vector<int> thread_counts = {1, 2};
  std::vector<SceneFiles> files;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    auto value = [&]() -> std::string {
      if (a + 1 >= argc) usage(arg + " needs a value");
      return argv[++a];
    };
    if (arg == "--model") model_path = value();
    else if (arg == "--calls") calls = std::atoi(value().c_str());
    else if (arg == "--warmup") warmup = std::atoi(value().c_str());
    else if (arg == "--threads") thread_counts = catf::bench::int_list(value());
    else if (arg == "--scene") files.push_back(parse_scene(value()));
    else if (arg == "--write-scenes") write_dir = value();
    else if (arg == "--no-tune") tune = false;
    else usage("unknown argument " + arg);
  }
  if (calls < 1 || warmup < 0 || thread_counts.empty()) usage("--calls must be >= 1, --warmup >= 0, --threads a list");
  if (tune) cp::tune_allocator();  // first, before libtorch starts its threads
  try {
    if (files.empty()) {
      files = default_scenes();
      for (const SceneFiles& f : files)
        if (!fs::exists(f.tracks)) {
          std::fprintf(stderr, "latency_bench: skipped: %s is not there (../shared/data)\n", f.tracks.c_str());
          return 77;
        }
    }
    const cp::Predictor model = model_path == "cv"    ? cp::Predictor::constant_velocity()
                                : model_path.empty() ? cp::Predictor::load_default()
                                                     : cp::Predictor::load(model_path);
    std::vector<Scene> scenes;
    for (const SceneFiles& f : files) scenes.push_back(load_scene(f));
    if (!write_dir.empty()) write_scenes(scenes, write_dir);
    for (const Scene& s : scenes) {
      std::vector<double> p50(thread_counts.size());
      for (std::size_t t = 0; t < thread_counts.size(); ++t) run(model, s, thread_counts[t], calls, warmup, tune, &p50[t]);
      for (std::size_t t = 1; t < thread_counts.size(); ++t)
        std::printf("{\"bench\":\"latency_threads\",\"scene\":\"%s\",\"threads\":%d,\"reference_threads\":%d,"
                    "\"p50_speedup\":%.3f}\n",
                    s.files.name.c_str(), thread_counts[t], thread_counts[0], p50[0] / p50[t]);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "latency_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
