#include "catf/predictor/corpus.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <numeric>
#include <sstream>

#include "catf/common/checksum.h"
#include "catf/common/csv.h"
#include "catf/common/file_io.h"
#include "catf/dataset/samples.h"
#include "catf/dataset/stats.h"
#include "catf/predictor/data.h"
#include "feature_cache.h"

namespace catf::predictor {

namespace fs = std::filesystem;
using internal::FilePart;

// Bump when what a cache holds, or how it is computed, changes: older entries are then rebuilt.
constexpr const char* kCacheVersion = "catf-features-3";

std::vector<RecordingFile> read_manifest(const std::string& path) {
  std::istringstream in(read_file(path, text_input("manifest", true, std::size_t{64} << 20)));
  const fs::path dir = fs::path(path).parent_path();
  std::vector<RecordingFile> files;
  std::map<std::pair<std::string, std::string>, int> seen;  // (map, tracks) -> its line
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    line = line.substr(0, line.find('#'));
    std::istringstream fields(line);
    std::vector<std::string> f;
    for (std::string w; fields >> w;) f.push_back(w);
    if (f.empty()) continue;
    const std::string where = path + ": line " + std::to_string(number) + ": ";
    if (f.size() < 2) throw Error(where + "expected MAP TRACKS [stride=S] [weight=W] [split=NAME], got one field");
    RecordingFile r;
    for (std::size_t k = 2; k < f.size(); ++k) {
      const std::size_t eq = f[k].find('=');
      long long v = 0;
      const std::string name = f[k].substr(0, eq);
      if (name == "split" && eq != std::string::npos) {
        const std::string value = f[k].substr(eq + 1);
        if (value != "train" && value != "val" && value != "test")
          throw Error(where + "'" + f[k] + "' is not split=train, split=val or split=test");
        r.split = dataset::parse_split(value);
        continue;
      }
      if (eq == std::string::npos || !csv::parse_int(f[k].substr(eq + 1), v) || v < 1 || v > 1000 ||
          (name != "stride" && name != "weight"))
        throw Error(where + "'" + f[k] + "' is not stride=S or weight=W (1..1000)");
      (name == "stride" ? r.stride : r.weight) = static_cast<int>(v);
    }
    const auto resolve = [&](const std::string& p) { return fs::path(p).is_absolute() ? p : (dir / p).string(); };
    r.map = resolve(f[0]);
    r.tracks = resolve(f[1]);
    r.key = f[1];
    for (const std::string* p : {&r.map, &r.tracks}) {
      std::error_code ec;
      if (!fs::exists(*p, ec)) throw Error(path + ": line " + std::to_string(number) + ": " + *p + " does not exist");
    }
    // A recording listed twice would be read, cached and weighed twice: refused before anything is read.
    const auto key = std::make_pair(fs::path(r.map).lexically_normal().string(), fs::path(r.tracks).lexically_normal().string());
    if (const auto [it, fresh] = seen.emplace(key, number); !fresh)
      throw Error(where + "the recording " + f[1] + " on " + f[0] + " is listed again (first on line " +
                  std::to_string(it->second) + "); use weight=W to weigh a recording more");
    files.push_back(std::move(r));
  }
  if (files.empty()) throw Error(path + ": the manifest lists no recording (lines MAP TRACKS)");
  return files;
}

std::vector<RecordingFile> read_manifests(const std::vector<std::string>& paths, std::string& label) {
  std::vector<RecordingFile> files;
  for (const std::string& path : paths) {
    std::vector<RecordingFile> listed = read_manifest(path);
    files.insert(files.end(), listed.begin(), listed.end());
    label += (label.empty() ? "" : "; ") + std::string("manifest ") + path;
  }
  return files;
}

namespace {

std::string file_hash(const std::string& path, const char* what) {
  const std::string bytes = read_file(path, {std::size_t{4} << 30, what, false});
  return checksum_hex(fnv1a(bytes.data(), bytes.size()));
}

// Whole files dealt out by a seeded shuffle of their keys (their order in the list does not matter).
std::vector<dataset::Split> deal_files(const std::vector<RecordingFile>& files, const dataset::SplitOptions& o) {
  std::vector<dataset::Recording> named(files.size());
  for (std::size_t i = 0; i < files.size(); ++i) {
    named[i].source = files[i].key;
    named[i].scene_id = files[i].key;
  }
  dataset::SplitOptions by_scene = o;
  by_scene.min_scenes = 0;
  return dataset::plan_splits(named, {}, by_scene).scene;
}

std::string describe(const std::string& label, std::size_t files) {
  return (label.empty() ? "" : label + ", ") + std::to_string(files) + " recording file" + (files == 1 ? "" : "s");
}

}  // namespace

struct Corpus::Part {
  FilePart data;
  std::vector<dataset::Split> split;  // per sample
};

std::string default_cache_dir() {
  if (const char* d = std::getenv("CATF_CACHE_DIR"); d && *d) return d;
  if (const char* d = std::getenv("XDG_CACHE_HOME"); d && *d) return std::string(d) + "/catf";
  if (const char* d = std::getenv("HOME"); d && *d) return std::string(d) + "/.cache/catf";
  return "";
}

Corpus::Corpus(std::vector<RecordingFile> files, const FeatureSpec& spec, CorpusOptions options)
    : SampleSource(spec, describe(options.label, files.size())), files_(std::move(files)), options_(std::move(options)) {
  if (files_.empty()) throw Error("no recordings given");
  std::map<std::string, std::uint16_t> by_path;
  for (const RecordingFile& f : files_) {
    const std::string key = fs::path(f.map).lexically_normal().string();
    auto [it, fresh] = by_path.emplace(key, static_cast<std::uint16_t>(maps_.size()));
    if (fresh) {
      if (maps_.size() >= 65535) throw Error("more than 65535 maps");
      CorpusMap m;
      m.path = f.map;
      m.map = map::load_map(f.map, options_.map_options);
      for (const std::string& w : m.map.report.warnings)
        if (options_.warn) options_.warn(w);
      m.index = std::make_unique<map::GridIndex>(map::GridIndex::build(m.map));
      maps_.push_back(std::move(m));
      map_hash_.push_back(file_hash(f.map, "map"));
    }
    file_map_.push_back(it->second);
  }
  std::map<std::string, int> names;
  for (const RecordingFile& f : files_) {
    const fs::path p(f.tracks);
    file_name_.push_back(p.parent_path().filename().string() + "/" + file_stem(f.tracks));
    ++names[file_name_.back()];
  }
  for (std::size_t i = 0; i < files_.size(); ++i)
    if (names[file_name_[i]] > 1) file_name_[i] = files_[i].key;
  // Pinned files keep their split; the others are dealt out whole when there are enough of them,
  // else each is split by time blocks (file_split_ None).
  std::vector<RecordingFile> dealt;
  for (const RecordingFile& f : files_)
    if (f.split == dataset::Split::None) dealt.push_back(f);
  by_file_ = dealt.size() >= std::max<std::size_t>(options_.split.min_scenes, 3);
  const std::vector<dataset::Split> deal = by_file_ ? deal_files(dealt, options_.split) : std::vector<dataset::Split>(dealt.size(), dataset::Split::None);
  for (std::size_t i = 0, d = 0; i < files_.size(); ++i)
    file_split_.push_back(files_[i].split != dataset::Split::None ? files_[i].split : deal[d++]);
}

// What a file's cached features depend on: the cache's version, the map's and the file's bytes,
// and every setting of the sampling and the features.
std::string Corpus::cache_key(std::size_t i) const {
  const RecordingFile& file = files_[i];
  std::ostringstream key;
  key << kCacheVersion << '\n'
      << map_hash_[file_map_[i]] << '\n'
      << file_hash(file.tracks, "tracks file") << '\n'
      << static_cast<int>(options_.track_format) << " stride " << stride_of(i) << " history " << spec_.history
      << " future " << spec_.future << " raster " << spec_.raster_size << " res " << spec_.raster_resolution
      << " partial " << spec_.partial_history << (spec_.partial_future ? " gaps within-recording" : "")
      << (spec_.fill_history ? " filled " + std::to_string(spec_.dt) : std::string())
      << (spec_.unknown_outside_map ? " unmapped" : "")
      << (spec_.neighbours ? " neighbours" : "");
  for (const std::string& t : options_.types) key << " type " << t;
  return key.str();
}

// The cache entry's features, when it holds this key's; a damaged entry is rebuilt (false).
bool Corpus::read_cached(const std::string& cache, const std::string& key, Part& part) const {
  try {
    part.data = internal::decode_part(read_file(cache, {std::size_t{64} << 30, "feature cache", false}), spec_, key, cache);
    return true;
  } catch (const Error& e) {
    if (options_.warn) options_.warn(std::string(e.what()) + "; rebuilding it");
  } catch (const std::exception& e) {  // any damage, even one that sizes an allocation: rebuild
    if (options_.warn) options_.warn(cache + ": " + e.what() + "; rebuilding it");
  }
  return false;
}

std::vector<dataset::Recording> Corpus::read_recordings(std::size_t i) const {
  dataset::TrackReadOptions read;
  read.format = options_.track_format;
  return dataset::read_tracks(files_[i].tracks, read);
}

// The file's recordings read, their samples enumerated and their features built.
void Corpus::build_part(std::size_t i, Part& part) const {
  const std::vector<dataset::Recording> recordings = read_recordings(i);
  const map::GridIndex& index = *maps_[file_map_[i]].index;
  const dataset::OutsideCount out = dataset::positions_outside(recordings, index.stats().map_extent);
  part.data.positions = out.total;
  part.data.outside = out.outside;
  part.data.longest = dataset::longest_observed_run(recordings);
  dataset::SampleOptions sampling = sample_options(spec_);
  sampling.stride = stride_of(i);
  sampling.types = options_.types;
  const std::vector<dataset::SampleRef> refs = dataset::enumerate_samples(recordings, sampling);
  part.data.features = Features(spec_);
  const MapContext context(&maps_[file_map_[i]].map, index, spec_);
  append_features(part.data.features, recordings, refs, context, 0, options_.threads);
  for (const dataset::SampleRef& r : refs) {
    part.data.recording.push_back(r.recording);
    part.data.frame.push_back(r.frame);
  }
  for (const dataset::Recording& r : recordings) part.data.recordings.push_back({r.scene_id, r.frame_count});
}

// Each sample's off-road flag, split (the file's when whole files are dealt out, else the file's
// own plan), map and scene id.
void Corpus::assign_samples(std::size_t i, Part& part) const {
  const RecordingFile& file = files_[i];
  const std::size_t n = part.data.features.count;
  Features& features = part.data.features;
  features.off_road.resize(n);
  for (std::size_t s = 0; s < n; ++s)
    features.off_road[s] = maps_[file_map_[i]].index->drivable(features.pose[3 * s], features.pose[3 * s + 1]) ? 0 : 1;
  if (file_split_[i] != dataset::Split::None) {
    part.split.assign(n, file_split_[i]);
  } else {
    std::vector<dataset::Recording> named(part.data.recordings.size());
    for (std::size_t r = 0; r < named.size(); ++r) {
      named[r].source = file.key;
      named[r].scene_id = part.data.recordings[r].scene_id;
      named[r].frame_count = part.data.recordings[r].frame_count;
    }
    const dataset::SampleOptions sampling = sample_options(spec_);
    const dataset::SplitPlan plan = dataset::plan_splits(named, sampling, options_.split);
    for (std::size_t s = 0; s < n; ++s)
      part.split.push_back(dataset::split_of(plan, {part.data.recording[s], 0, part.data.frame[s]}));
  }
  part.data.features.map_id.assign(n, file_map_[i]);
  for (std::size_t s = 0; s < n; ++s)
    part.data.features.scene_id[s] =
        scene_id(i, part.data.recordings[part.data.recording[s]].scene_id, part.data.recordings.size());
}

Corpus::Part Corpus::load(std::size_t i) {
  const RecordingFile& file = files_[i];
  const auto start = std::chrono::steady_clock::now();
  const std::string k = cache_key(i);
  const std::string cache =
      options_.cache_dir.empty()
          ? std::string()
          : (fs::path(options_.cache_dir) / (file_stem(file.tracks) + "-" + checksum_hex(fnv1a(k.data(), k.size())) + ".catffeat"))
                .string();
  Part part;
  std::error_code ec;
  // The cache is catf's own, named by no user: an entry that is not a regular file (a link, a
  // device, a pipe) is neither read nor written through, but left alone with a warning.
  const fs::file_status status = cache.empty() ? fs::file_status{} : fs::symlink_status(cache, ec);
  const bool foreign = fs::exists(status) && !fs::is_regular_file(status);
  if (foreign && options_.warn)
    options_.warn(cache + ": a feature cache entry that is not a regular file; left alone, the features built in memory");
  const bool cached = !cache.empty() && !foreign && fs::exists(status) && read_cached(cache, k, part);
  if (!cached) {
    build_part(i, part);
    if (!cache.empty() && !foreign) {
      fs::create_directories(options_.cache_dir, ec);
      write_file_atomically(cache, internal::encode_part(part.data, k));
    }
  }
  (cached ? hits_ : misses_) += 1;
  longest_ = std::max(longest_, part.data.longest);
  if (part.data.outside * 10 > part.data.positions && options_.warn) {
    char text[96];
    std::snprintf(text, sizeof text, "%.1f %% of the track positions (%zu of %zu)",
                  100.0 * static_cast<double>(part.data.outside) / static_cast<double>(part.data.positions),
                  part.data.outside, part.data.positions);
    options_.warn(file.tracks + ": " + text + " lie outside the map's extent (" + file.map +
                  "): are the tracks from this map and in its frame?");
  }
  assign_samples(i, part);
  if (options_.progress) {
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    char line[512];
    std::snprintf(line, sizeof line, "features: %s: %zu samples, %s in %.1f s (%.0f samples/s)", file.key.c_str(),
                  part.data.features.count, cached ? "from the cache" : "built", secs,
                  static_cast<double>(part.data.features.count) / std::max(secs, 1e-9));
    options_.progress(line);
  }
  return part;
}

std::vector<const map::GridIndex*> Corpus::indexes() const {
  std::vector<const map::GridIndex*> out;
  for (const CorpusMap& m : maps_) out.push_back(m.index.get());
  return out;
}

void Corpus::visit_recordings(const std::function<bool(const std::string& scene)>& wanted,
                              const RecordingVisitor& visit) const {
  for (std::size_t i = 0; i < files_.size(); ++i)
    if (wanted(file_name_[i])) visit(file_map_[i], file_name_[i], read_recordings(i));
}

Features Corpus::features(dataset::Split split, std::size_t max_samples, std::vector<std::size_t>* visits) {
  std::vector<std::size_t> chosen;
  for (std::size_t i = 0; i < files_.size(); ++i)
    if (file_split_[i] == dataset::Split::None || split == dataset::Split::None || file_split_[i] == split) chosen.push_back(i);
  // With a cap, count first so the stride through the split is even and the same on every run.
  std::size_t total = 0;
  if (max_samples)
    for (std::size_t i : chosen) {
      const Part p = load(i);
      for (std::size_t s = 0; s < p.split.size(); ++s) total += split == dataset::Split::None || p.split[s] == split;
    }
  Features out{spec_};
  if (visits) visits->clear();
  std::size_t seen = 0, kept = 0;
  for (std::size_t i : chosen) {
    const Part p = load(i);
    const Features& f = p.data.features;
    std::vector<std::size_t> rows;
    for (std::size_t s = 0; s < f.count; ++s) {
      if (!(split == dataset::Split::None || p.split[s] == split)) continue;
      if (max_samples && total > max_samples) {
        const bool keep = kept < max_samples && seen * max_samples / total == kept;
        ++seen;
        if (!keep) continue;
        ++kept;
      }
      rows.push_back(s);
    }
    const std::size_t first = out.count;
    if (rows.size() == f.count) out.append(f);
    else out.append(f.subset(rows));
    const int copies = split == dataset::Split::Train ? files_[i].weight : 1;
    if (visits)
      for (int c = 0; c < copies; ++c)
        for (std::size_t r = first; r < out.count; ++r) visits->push_back(r);
  }
  return out;
}

}  // namespace catf::predictor
