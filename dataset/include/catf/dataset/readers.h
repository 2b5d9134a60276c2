// Reading tracks: INTERACTION CSV, CommonRoad XML (2018b and 2020a dynamic obstacles), l5kit zarr.
// Every reader validates what it reads and throws catf::Error (DataError, or the common CSV
// reader's error) naming the file, line or row and field.
#pragma once

#include <string>
#include <vector>

#include "catf/dataset/error.h"
#include "catf/dataset/tracks.h"

namespace catf::dataset {

enum class TrackFormat { Auto, Interaction, CommonRoad, L5kit };

// "interaction"|"csv", "commonroad"|"xml", "l5kit"|"zarr"; throws DataError otherwise.
TrackFormat parse_track_format(const std::string& name);
const char* track_format_name(TrackFormat format);
// A directory holding .zgroup/.zarray or an "agents" array is zarr; .xml is CommonRoad; .csv
// (or anything else whose first line has track_id and frame_id) is INTERACTION. A ".gz" suffix is
// looked through: every file reader takes gzip-compressed files (detected by content).
TrackFormat detect_track_format(const std::string& path);

struct TrackReadOptions {
  TrackFormat format = TrackFormat::Auto;
  // l5kit: add the ego (from frames.ego_translation / ego_rotation) as a track with id "ego".
  bool l5kit_ego = false;
};

// Reads any supported file; one Recording per scene (l5kit scenes, INTERACTION case_id values).
std::vector<Recording> read_tracks(const std::string& path, const TrackReadOptions& options = {});

// INTERACTION: header naming at least track_id, frame_id, x, y (in any order; also timestamp_ms,
// agent_type, vx, vy, psi_rad, length, width and case_id when present). One recording per
// case_id, else one for the file; its scene_id is the file stem (plus "_case<N>").
std::vector<Recording> read_interaction_csv(const std::string& path);
std::vector<Recording> parse_interaction_csv(const std::string& text, const std::string& name);
// Writes the INTERACTION columns (track_id,frame_id,timestamp_ms,agent_type,x,y,vx,vy,psi_rad,
// length,width) atomically (temporary file, then rename), rows ordered by track then frame.
void write_interaction_csv(const std::string& path, const Recording& recording);
std::string format_interaction_csv(const Recording& recording);

// CommonRoad: each <dynamicObstacle> (2020a) and each <obstacle> whose <role> is dynamic (2018b):
// the initial state and the trajectory's states, one frame per time step.
Recording read_commonroad(const std::string& path);
Recording parse_commonroad(const std::string& text, const std::string& name);

// l5kit zarr v2 (scenes, frames, agents), one Recording per scene; the agent's type is the argmax
// of its label_probabilities, named after the l5kit label without "PERCEPTION_LABEL_".
std::vector<Recording> read_l5kit_zarr(const std::string& directory, bool include_ego = false);

}  // namespace catf::dataset
