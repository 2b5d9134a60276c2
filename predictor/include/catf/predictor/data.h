// From recordings on maps to a model's features for a split: the data part's sampling
// (enumerate_samples: t = 0, stride, 2 stride, ... from each recording's first frame; every
// history and future frame present) and its splits (plan_splits: by scene, or by time blocks).
// What `catf train` trains on and what an evaluation over a split reads.
#pragma once

#include <cstddef>
#include <set>
#include <string>
#include <vector>

#include "catf/dataset/split.h"
#include "catf/dataset/tracks.h"
#include "catf/feasibility/losses.h"
#include "catf/map/drivable_map.h"
#include "catf/map/grid_index.h"
#include "catf/predictor/features.h"

namespace catf::predictor {

// Recordings on one map. The pointers must outlive the features' use.
struct DataSource {
  std::string name;
  const map::DrivableMap* map = nullptr;  // may be null (an index from a file: rasters without lanes)
  const map::GridIndex* index = nullptr;
  const std::vector<dataset::Recording>* recordings = nullptr;
};

struct DataOptions {
  int stride = 10;                  // frames between a track's candidate samples
  std::set<std::string> types;      // only agents of these types (empty: all)
  dataset::SplitOptions split;      // fractions and seed of plan_splits
  std::size_t max_samples = 0;      // keep at most this many, evenly strided (0: all)
  unsigned threads = 0;             // for rendering rasters (0: hardware concurrency)
};

// The features of one split (Split::None: every sample, no split) over the sources; map ids are
// the sources' indices. The spec says what to extract (history, future, raster).
Features split_features(const std::vector<DataSource>& sources, const FeatureSpec& spec, dataset::Split split,
                        const DataOptions& options = {});

// The signed distance field of a map for the off-road loss, at `resolution` metres (0: the
// finest of 0.1, 0.2, 0.4, ... m that stays within 2^23 cells). free_outside_map: no loss beyond
// the map's extent (ModelConfig::unknown_outside_map).
feasibility::SignedDistanceField build_sdf(const map::GridIndex& index, double resolution = 0.0, unsigned threads = 0,
                                           bool free_outside_map = false);

}  // namespace catf::predictor
