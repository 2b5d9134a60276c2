#include "catf/predictor/sample_source.h"

#include <algorithm>

#include "catf/dataset/stats.h"
#include "catf/predictor/error.h"

namespace catf::predictor {

std::vector<std::unique_ptr<feasibility::SignedDistanceField>> SampleSource::sdfs(bool free_outside_map) const {
  std::vector<std::unique_ptr<feasibility::SignedDistanceField>> out;
  for (const map::GridIndex* index : indexes())
    out.push_back(std::make_unique<feasibility::SignedDistanceField>(build_sdf(*index, 0.0, 0, free_outside_map)));
  return out;
}

void SampleSource::no_samples(const std::string& split) const {
  const int needs = spec_.history + 1 + spec_.future;
  throw PredictorError("the " + split + " split has no samples: a sample needs " + std::to_string(needs) +
                       " consecutive frames of one agent (" + std::to_string(spec_.history) +
                       " of history, the present, " + std::to_string(spec_.future) +
                       " of future); the longest track has " + std::to_string(longest_track()) +
                       (split == "all" ? "" : "; --split all takes every sample") +
                       "; --history and --future shorten what a sample needs");
}

namespace {

// Synthetic towns, each its own map and one recording, generated once.
class TownSamples final : public SampleSource {
 public:
  TownSamples(const dataset::TownOptions& first, int count, const FeatureSpec& spec, const DataOptions& sampling)
      : SampleSource(spec, describe(first, count)), sampling_(sampling) {
    for (int k = 0; k < count; ++k) {
      dataset::TownOptions o = first;
      o.seed = first.seed + static_cast<std::uint64_t>(k);
      dataset::Town t = dataset::generate_town(o);
      Town town;
      town.name = "town_seed" + std::to_string(o.seed);
      town.index = std::make_unique<map::GridIndex>(map::GridIndex::build(t.map));
      town.map = std::move(t.map);
      town.recordings.push_back(std::move(t.tracks));
      towns_.push_back(std::move(town));
    }
  }

  Features features(dataset::Split split, std::size_t max_samples, std::vector<std::size_t>* visits) override {
    if (visits) visits->clear();
    std::vector<DataSource> refs;
    for (const Town& t : towns_) refs.push_back({t.name, &t.map, t.index.get(), &t.recordings});
    DataOptions o = sampling_;
    o.max_samples = max_samples;
    return split_features(refs, spec_, split, o);
  }

  std::vector<const map::GridIndex*> indexes() const override {
    std::vector<const map::GridIndex*> out;
    for (const Town& t : towns_) out.push_back(t.index.get());
    return out;
  }

  void visit_recordings(const std::function<bool(const std::string& scene)>& wanted,
                        const RecordingVisitor& visit) const override {
    for (std::size_t k = 0; k < towns_.size(); ++k)
      if (wanted(towns_[k].name)) visit(static_cast<std::uint16_t>(k), towns_[k].name, towns_[k].recordings);
  }

  std::int64_t longest_track() const override {
    std::int64_t best = 0;
    for (const Town& t : towns_) best = std::max(best, dataset::longest_observed_run(t.recordings));
    return best;
  }

 private:
  struct Town {
    std::string name;
    map::DrivableMap map;
    std::unique_ptr<map::GridIndex> index;
    std::vector<dataset::Recording> recordings;
  };

  static std::string describe(const dataset::TownOptions& first, int count) {
    return "synthetic towns seed " + std::to_string(first.seed) + ".." + std::to_string(first.seed + count - 1) + ", " +
           std::to_string(first.columns) + "x" + std::to_string(first.rows) + ", " + std::to_string(first.duration_s) +
           " s, " + std::to_string(first.vehicles) + " vehicles";
  }

  DataOptions sampling_;
  std::vector<Town> towns_;
};

}  // namespace

std::unique_ptr<SampleSource> town_samples(const dataset::TownOptions& first, int count, const FeatureSpec& spec,
                                           const DataOptions& sampling) {
  if (count < 1) throw PredictorError("town_samples: at least one town, got " + std::to_string(count));
  return std::make_unique<TownSamples>(first, count, spec, sampling);
}

}  // namespace catf::predictor
