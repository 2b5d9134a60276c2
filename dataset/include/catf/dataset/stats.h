// Counts over recordings: what `catf dataset stats` prints.
#pragma once

#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "catf/dataset/samples.h"
#include "catf/dataset/tracks.h"
#include "catf/map/geometry.h"

namespace catf::dataset {

struct TrackStats {
  std::size_t recordings = 0;
  std::size_t tracks = 0;          // distinct agents (per recording, summed)
  std::size_t states = 0;          // agent observations
  std::size_t frames = 0;          // frames spanned (per recording, summed)
  double duration_s = 0.0;         // (frames - 1) x dt per recording, summed
  std::size_t samples = 0;         // samples under the given SampleOptions
  std::size_t approximate_states = 0;  // read from uncertain values (Recording::approximate_states)
  std::map<std::string, std::size_t> tracks_per_type;  // a track counts under its Track::type
  std::map<std::string, std::size_t> states_per_type;
};

TrackStats compute_stats(const std::vector<Recording>& recordings, const SampleOptions& sampling = {});

// How many observed positions lie outside `extent` (a map's extent), of `total` observed.
struct OutsideCount {
  std::size_t outside = 0, total = 0;
  double fraction() const { return total ? static_cast<double>(outside) / static_cast<double>(total) : 0.0; }
};
OutsideCount positions_outside(const std::vector<Recording>& recordings, const map::Box& extent);

// The most consecutive frames in which any one track is observed (what a sample needs: history +
// 1 + future of them).
std::int64_t longest_observed_run(const std::vector<Recording>& recordings);

}  // namespace catf::dataset
