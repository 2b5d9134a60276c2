
#include "tracks_flag.h"

#include <cstdio>

#include "catf/dataset/readers.h"
#include "catf/dataset/stats.h"

namespace catf::cli {

dataset::TrackFormat tracks_format_flag(const Args& args) {
  if (!args.has("--tracks-format")) return dataset::TrackFormat::Auto;
  return as_usage_error([&] { return dataset::parse_track_format(args.get("--tracks-format")); });
}

std::vector<dataset::Recording> read_tracks_flag(const Args& args, const map::GridIndex* index) {
  dataset::TrackReadOptions read;
  read.format = tracks_format_flag(args);
  read.l5kit_ego = args.has("--l5kit-ego");
  const std::string path = args.require("--tracks");
  std::vector<dataset::Recording> recordings = dataset::read_tracks(path, read);
  if (index) {
    const map::Box& e = index->stats().map_extent;
    const dataset::OutsideCount c = dataset::positions_outside(recordings, e);
    if (c.fraction() > 0.10)
      std::fprintf(stderr,
                   "warning: %s: %.1f %% of the track positions (%zu of %zu) lie outside the map's extent "
                   "(x %.1f..%.1f, y %.1f..%.1f): are the tracks from this map and in its frame?\n",
                   path.c_str(), 100.0 * c.fraction(), c.outside, c.total, e.min_x, e.max_x, e.min_y, e.max_y);
  }
  return recordings;
}

}  // namespace catf::cli

