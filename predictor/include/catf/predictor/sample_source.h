// Where a command's samples come from, behind one interface: recordings on their maps (Corpus,
// corpus.h, with its feature cache) or synthetic towns generated from a seed (town_samples).
// Training, calibration and evaluation read a split's features from it, and the maps' indexes
// and off-road fields that go with them; neither they nor the CLI ask which kind it is.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "catf/dataset/split.h"
#include "catf/dataset/town.h"
#include "catf/dataset/tracks.h"
#include "catf/feasibility/losses.h"
#include "catf/map/grid_index.h"
#include "catf/predictor/data.h"
#include "catf/predictor/features.h"

namespace catf::predictor {

class SampleSource {
 public:
  virtual ~SampleSource() = default;
  SampleSource(const SampleSource&) = delete;
  SampleSource& operator=(const SampleSource&) = delete;

  // The features of a split (Split::None: every sample), at most max_samples (0: all), evenly
  // strided, the same on every run; map ids index indexes(). `visits` (Split::Train): the rows
  // each sample's weight repeats it in (Corpus::features); cleared where nothing is weighted.
  virtual Features features(dataset::Split split, std::size_t max_samples = 0,
                            std::vector<std::size_t>* visits = nullptr) = 0;
  // One grid index per map id.
  virtual std::vector<const map::GridIndex*> indexes() const = 0;
  // The most consecutive frames any track read so far is observed in.
  virtual std::int64_t longest_track() const = 0;
  // The recordings of each file (or town) that `wanted` asks for by the scene id its samples
  // carry before "@FRAME", read again, with its map id: for the checks that need whole tracks
  // (the agents that have stood still for 10 s as obstacles, where a sample holds 1 s).
  using RecordingVisitor =
      std::function<void(std::uint16_t map_id, const std::string& scene, const std::vector<dataset::Recording>&)>;
  virtual void visit_recordings(const std::function<bool(const std::string& scene)>& wanted,
                                const RecordingVisitor& visit) const = 0;

  const FeatureSpec& spec() const { return spec_; }
  // What the samples are, for logs and model files.
  const std::string& description() const { return description_; }
  // The off-road loss's fields, one per map id; free_outside_map: none beyond each map's extent.
  std::vector<std::unique_ptr<feasibility::SignedDistanceField>> sdfs(bool free_outside_map) const;
  // Throws PredictorError for a split (named as --split names it) without samples: what a
  // sample needs, what the data has, and what would give samples.
  [[noreturn]] void no_samples(const std::string& split) const;

 protected:
  SampleSource(const FeatureSpec& spec, std::string description) : spec_(spec), description_(std::move(description)) {}
  FeatureSpec spec_;

 private:
  std::string description_;
};

// `count` synthetic towns: town k generated from `first` with seed first.seed + k, sampled as
// `sampling` says (its max_samples is overridden by features' argument).
std::unique_ptr<SampleSource> town_samples(const dataset::TownOptions& first, int count, const FeatureSpec& spec,
                                           const DataOptions& sampling);

}  // namespace catf::predictor
