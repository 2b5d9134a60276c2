#include "catf/dataset/stats.h"

#include <algorithm>

namespace catf::dataset {

TrackStats compute_stats(const std::vector<Recording>& recordings, const SampleOptions& sampling) {
  TrackStats s;
  s.recordings = recordings.size();
  for (std::size_t r = 0; r < recordings.size(); ++r) {
    const Recording& rec = recordings[r];
    s.approximate_states += rec.approximate_states;
    s.tracks += rec.tracks.size();
    s.frames += static_cast<std::size_t>(rec.frame_count);
    s.duration_s += rec.duration_s();
    for (const Track& t : rec.tracks) {
      ++s.tracks_per_type[rec.type_names.at(t.type)];
      for (std::size_t k = 0; k < t.states.size(); ++k)
        if (t.present[k]) {
          ++s.states;
          ++s.states_per_type[rec.type_names.at(t.states[k].type)];
        }
    }
    s.samples += enumerate_samples(rec, static_cast<std::uint32_t>(r), sampling).size();
  }
  return s;
}

OutsideCount positions_outside(const std::vector<Recording>& recordings, const map::Box& extent) {
  OutsideCount c;
  for (const Recording& rec : recordings)
    for (const Track& t : rec.tracks)
      for (std::size_t k = 0; k < t.states.size(); ++k) {
        if (!t.present[k]) continue;
        ++c.total;
        c.outside += !extent.contains(t.states[k].x, t.states[k].y);
      }
  return c;
}

std::int64_t longest_observed_run(const std::vector<Recording>& recordings) {
  std::int64_t best = 0;
  for (const Recording& rec : recordings)
    for (const Track& t : rec.tracks) {
      std::int64_t run = 0;
      for (std::uint8_t p : t.present) {
        run = p ? run + 1 : 0;
        best = std::max(best, run);
      }
    }
  return best;
}

}  // namespace catf::dataset
