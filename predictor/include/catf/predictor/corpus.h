// Many recordings on their maps, as training and evaluation read them: a list of (map, tracks)
// files (a manifest, or pairs given on the command line), each map loaded once, each
// recording's features built once and cached on disk, splits by whole recording.
//
// Samples' scene ids name their file uniquely ("DR_USA_Intersection_GL/vehicle_tracks_000", the
// tracks file's folder and stem; the whole path where those collide), and the recording within
// it when a file holds several.
//
// Splits: with at least SplitOptions::min_scenes files, whole files are dealt out to train, val
// and test (a seeded shuffle of their names: no file has samples in two splits); with fewer,
// each file is split on its own as dataset::plan_splits does (by scene, or by time blocks).
//
// The cache: one file per recording file and feature spec, named after the tracks file and a
// hash of everything its features depend on (the map's and the tracks' bytes, the spec, the
// sampling), written atomically and checksummed; a stale or corrupt entry is rebuilt.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "catf/dataset/readers.h"
#include "catf/dataset/split.h"
#include "catf/feasibility/losses.h"
#include "catf/map/grid_index.h"
#include "catf/map/load.h"
#include "catf/predictor/features.h"
#include "catf/predictor/sample_source.h"

namespace catf::predictor {

struct RecordingFile {
  std::string map, tracks;  // paths as opened
  std::string key;          // the name splits and the cache use: the tracks path as written
  int stride = 0;           // frames between candidate samples (0: the corpus's)
  int weight = 1;           // copies of each training sample (val and test take one)
  // The split the manifest pins this file to (split=NAME); None: dealt out with the others.
  dataset::Split split = dataset::Split::None;
};

// MANIFEST: one recording per line, "MAP TRACKS [stride=S] [weight=W]", whitespace-separated,
// paths relative to the manifest's directory unless absolute; '#' starts a comment, blank lines
// are skipped. stride=S samples this file every S frames instead of the corpus's stride;
// weight=W repeats its training samples W times (a small data set of another kind of traffic,
// such as highways, weighs more); split=train|val|test pins the file to that split, outside the
// shuffle that deals the others (so adding pinned files leaves the others' split as it was: a
// calibration set of another kind of traffic beside a model's own validation split). Errors name
// the manifest and the line.
std::vector<RecordingFile> read_manifest(const std::string& path);
// Every manifest's recordings, in order; `label` (CorpusOptions::label) gains "manifest PATH" for
// each, "; "-separated.
std::vector<RecordingFile> read_manifests(const std::vector<std::string>& paths, std::string& label);

// The feature cache's default directory: $CATF_CACHE_DIR, else $XDG_CACHE_HOME/catf, else
// ~/.cache/catf; empty when none of them is set.
std::string default_cache_dir();

struct CorpusOptions {
  map::LoadOptions map_options;
  dataset::TrackFormat track_format = dataset::TrackFormat::Auto;
  int stride = 10;                 // frames between a track's candidate samples
  std::set<std::string> types;     // only agents of these types (empty: all)
  dataset::SplitOptions split;
  std::string cache_dir;           // empty: no cache
  unsigned threads = 0;            // for rendering rasters (0: hardware concurrency)
  // A line now and then: which recording, how many samples, cached or built, samples/s.
  std::function<void(const std::string&)> progress;
  std::function<void(const std::string&)> warn;  // map warnings, tracks off their map
  // What the files are, for description(): "LABEL, N recording files" ("N recording files" alone
  // when empty).
  std::string label;
};

struct CorpusMap {
  std::string path;
  map::DrivableMap map;
  std::unique_ptr<map::GridIndex> index;
};

class Corpus final : public SampleSource {
 public:
  // Loads every distinct map (throws catf::Error naming the file on a bad one); the recordings
  // are read when their features are first needed.
  Corpus(std::vector<RecordingFile> files, const FeatureSpec& spec, CorpusOptions options);

  // The features of a split (Split::None: every sample), map ids indexing maps(). At most
  // max_samples (0: all), evenly strided through the split, the same on every run. Every sample
  // once: a file's weight=W is represented by reference, in `visits` when given (Split::Train):
  // row indexes of the result, each file's rows W times over, in file order.
  Features features(dataset::Split split, std::size_t max_samples = 0,
                    std::vector<std::size_t>* visits = nullptr) override;
  std::vector<const map::GridIndex*> indexes() const override;
  void visit_recordings(const std::function<bool(const std::string& scene)>& wanted,
                        const RecordingVisitor& visit) const override;

  const std::vector<CorpusMap>& maps() const { return maps_; }
  const std::vector<RecordingFile>& files() const { return files_; }
  // The scene id of file i's samples of the recording named `recording` among the file's
  // `recordings`: the file's name ("LOCATION/vehicle_tracks_000"), followed by "/" and the
  // recording's when the file holds several.
  std::string scene_id(std::size_t i, const std::string& recording, std::size_t recordings) const {
    return recordings > 1 ? file_name_[i] + "/" + recording : file_name_[i];
  }
  // Whole files dealt to the splits (at least three unpinned files), rather than time blocks of each.
  bool split_by_file() const { return by_file_; }
  dataset::Split file_split(std::size_t file) const { return file_split_[file]; }
  // Cache use so far.
  std::size_t cache_hits() const { return hits_; }
  std::size_t cache_misses() const { return misses_; }
  // The most consecutive frames any track of the files read so far is observed in.
  std::int64_t longest_track() const override { return longest_; }

 private:
  struct Part;  // one file's features, with each sample's recording and local frame
  Part load(std::size_t file);
  // load's steps: the cache key, a cache entry read, the features built, the samples' splits.
  std::string cache_key(std::size_t file) const;
  bool read_cached(const std::string& cache, const std::string& key, Part& part) const;
  void build_part(std::size_t file, Part& part) const;
  std::vector<dataset::Recording> read_recordings(std::size_t file) const;  // the file's tracks
  void assign_samples(std::size_t file, Part& part) const;
  int stride_of(std::size_t file) const { return files_[file].stride > 0 ? files_[file].stride : options_.stride; }

  std::vector<RecordingFile> files_;
  CorpusOptions options_;
  std::vector<CorpusMap> maps_;
  std::vector<std::uint16_t> file_map_;
  std::vector<std::string> map_hash_;
  std::vector<std::string> file_name_;  // unique among the files: "LOCATION/vehicle_tracks_000"
  bool by_file_ = false;
  std::vector<dataset::Split> file_split_;
  std::size_t hits_ = 0, misses_ = 0;
  std::int64_t longest_ = 0;
};

}  // namespace catf::predictor
