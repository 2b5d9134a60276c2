#include "catf/predictor/data.h"

#include <cmath>

#include "catf/dataset/samples.h"

namespace catf::predictor {

Features split_features(const std::vector<DataSource>& sources, const FeatureSpec& spec, dataset::Split split,
                        const DataOptions& options) {
  Features out{spec};
  dataset::SampleOptions sampling = sample_options(spec);
  sampling.stride = options.stride;
  sampling.types = options.types;
  // Which samples, per source, before anything is rendered (so max_samples renders only those kept).
  std::vector<std::vector<dataset::SampleRef>> refs(sources.size());
  std::size_t total = 0;
  for (std::size_t s = 0; s < sources.size(); ++s) {
    const DataSource& src = sources[s];
    if (!src.index || !src.recordings) throw PredictorError("data source '" + src.name + "' has no index or recordings");
    std::vector<dataset::SampleRef> all = dataset::enumerate_samples(*src.recordings, sampling);
    if (split != dataset::Split::None) {
      const dataset::SplitPlan plan = dataset::plan_splits(*src.recordings, sampling, options.split);
      all = dataset::select_split(plan, all, split);
    }
    total += all.size();
    refs[s] = std::move(all);
  }
  if (options.max_samples && total > options.max_samples) {
    // An even stride through the concatenation, the same on every run.
    std::size_t seen = 0, kept = 0;
    for (std::vector<dataset::SampleRef>& r : refs) {
      std::vector<dataset::SampleRef> keep;
      for (const dataset::SampleRef& ref : r) {
        if (kept < options.max_samples && seen * options.max_samples / total == kept) {
          keep.push_back(ref);
          ++kept;
        }
        ++seen;
      }
      r = std::move(keep);
    }
  }
  for (std::size_t s = 0; s < sources.size(); ++s) {
    if (refs[s].empty()) continue;
    const MapContext context(sources[s].map, *sources[s].index, spec);
    append_features(out, *sources[s].recordings, refs[s], context, static_cast<std::uint16_t>(s), options.threads);
  }
  return out;
}

feasibility::SignedDistanceField build_sdf(const map::GridIndex& index, double resolution, unsigned threads,
                                           bool free_outside_map) {
  feasibility::SdfOptions o;
  o.threads = threads;
  o.free_outside_map = free_outside_map;
  if (resolution > 0.0) {
    o.resolution = resolution;
    return feasibility::SignedDistanceField::build(index, o);
  }
  const map::Box box = index.stats().extent;
  const double area = (box.width() + 2 * o.padding) * (box.height() + 2 * o.padding);
  o.resolution = 0.1;
  while (area / (o.resolution * o.resolution) > static_cast<double>(std::size_t{1} << 23)) o.resolution *= 2.0;
  return feasibility::SignedDistanceField::build(index, o);
}

}  // namespace catf::predictor
