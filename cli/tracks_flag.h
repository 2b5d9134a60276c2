// Reading what --tracks names (with --tracks-format), checked against the map it is used with.
#pragma once


#include <string>
#include <vector>

#include "args.h"
#include "catf/dataset/readers.h"
#include "catf/dataset/tracks.h"
#include "catf/map/grid_index.h"

namespace catf::cli {

// --tracks-format (Auto when absent); an unknown name is a UsageError.
dataset::TrackFormat tracks_format_flag(const Args& args);

// Reads --tracks. With an index, warns on stderr (the command goes on) when more than 10 % of the
// observed positions lie outside the map's extent: the tracks are probably from another map or
// in another frame.
std::vector<dataset::Recording> read_tracks_flag(const Args& args, const map::GridIndex* index);

}  // namespace catf::cli

