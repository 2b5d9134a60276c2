// The one track model of every reader: per agent and frame its position, heading, velocity,
// extent and type, in the map frame (metres, radians counter-clockwise from +x).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace catf::dataset {

struct AgentState {
  double x = 0.0, y = 0.0;            // centre, map frame (m)
  double heading = 0.0;               // rad, counter-clockwise from +x
  double vx = 0.0, vy = 0.0;          // velocity, map frame (m/s)
  double length = 0.0, width = 0.0;   // extent (m)
  std::uint16_t type = 0;             // index into Recording::type_names
};

// One agent over a run of consecutive frames. A frame inside the run where the agent was not
// observed (l5kit tracks have such gaps) keeps a placeholder state with present = 0.
struct Track {
  std::string id;                     // as written in the file ("17", "373", an l5kit track id)
  std::int64_t first_frame = 0;       // local frame index of states[0]
  std::vector<AgentState> states;
  std::vector<std::uint8_t> present;  // same size as states; 1 where observed
  std::uint16_t type = 0;             // the type seen most often (ties: the one seen first)
  // A benchmark case's agent to predict (Recording::present_frame >= 0); else unused.
  bool to_predict = false;

  std::int64_t end_frame() const { return first_frame + static_cast<std::int64_t>(states.size()); }
  bool has(std::int64_t frame) const {
    return frame >= first_frame && frame < end_frame() && present[static_cast<std::size_t>(frame - first_frame)];
  }
  // The state at a local frame, or nullptr where the agent was not observed.
  const AgentState* at(std::int64_t frame) const {
    return has(frame) ? &states[static_cast<std::size_t>(frame - first_frame)] : nullptr;
  }
  std::size_t observed() const;
};

// One scene: frames 0..frame_count-1 at a fixed period, and the agents seen in them.
struct Recording {
  std::string source;                 // the file or directory read
  std::string format;                 // "interaction", "commonroad", "l5kit"
  std::string scene_id;               // the scene's name (file stem, benchmark id, "scene 0", case id)
  double dt = 0.1;                    // seconds per frame
  std::int64_t first_frame_id = 0;    // the file's frame number / time step of local frame 0
  std::int64_t frame_count = 0;
  std::vector<std::string> type_names;
  std::vector<Track> tracks;
  // States read from uncertain values (CommonRoad: a position shape's centre, an interval's
  // midpoint); 0 for formats that have none.
  std::size_t approximate_states = 0;
  // A benchmark case (INTERACTION's prediction benchmark: frames 1..40, the present frame 10):
  // the local frame of the present, whose only samples are the tracks with to_predict. -1: an
  // ordinary recording, sampled at every stride.
  std::int64_t present_frame = -1;

  double duration_s() const { return frame_count > 1 ? static_cast<double>(frame_count - 1) * dt : 0.0; }
  std::uint16_t intern_type(const std::string& name);
  // Index of the track with this id, or -1.
  long find_track(const std::string& id) const;

  // Who is present at each frame; built by index_frames() (the readers call it).
  struct Presence {
    std::uint32_t track;
    std::uint32_t offset;  // index into that track's states
  };
  void index_frames();
  const Presence* frame_begin(std::int64_t frame) const { return presence_.data() + frame_start_[static_cast<std::size_t>(frame)]; }
  const Presence* frame_end(std::int64_t frame) const { return presence_.data() + frame_start_[static_cast<std::size_t>(frame) + 1]; }

 private:
  std::vector<std::size_t> frame_start_;
  std::vector<Presence> presence_;
};

// One observation of an agent at a local frame. Without a velocity (or heading) in the file,
// assemble_track derives it.
struct Observation {
  std::int64_t frame = 0;
  AgentState state;
  bool has_velocity = true, has_heading = true;
};

// The one way every reader builds a track: states over the frames from its first observation to
// its last, present where observed (observations sorted by frame, one per frame); a state without
// a velocity gets it from the neighbouring observed positions (central differences, one-sided at
// the ends and next to gaps, frames dt apart), then one without a heading gets the velocity's
// direction above 0.2 m/s, else the previous observed state's heading (0 for the first).
Track assemble_track(std::string id, const std::vector<Observation>& observations, double dt);

// A track holds a state for every frame of its span and a recording an entry for every frame, so
// their memory follows the spans, not the rows: a reader checks them before it assembles, and a
// small file whose frames lie millions apart is refused rather than allocated. Each track and all
// of them together may span at most 64 frames a row of the file and 2^20 more, and so may the
// recording. Errors are DataErrors naming `source` (and the line, where given).
class SpanBudget {
 public:
  explicit SpanBudget(std::string source) : source_(std::move(source)) {}
  // A track observed `rows` times between frames first and last (inclusive).
  void track(const std::string& id, std::int64_t first, std::int64_t last, std::size_t rows, std::size_t line = 0);
  // The recording's frames lo..hi (inclusive), once every track is in.
  void recording(std::int64_t lo, std::int64_t hi) const;
  // For a recording that spans its tracks' frames: the first and last of them, checked as
  // recording() checks (first > last when no track came).
  std::pair<std::int64_t, std::int64_t> tracks_frames() const;

 private:
  std::int64_t allowed(std::size_t rows) const;
  std::string where(std::size_t line) const;
  std::string source_;
  std::size_t rows_ = 0;
  std::int64_t spans_ = 0;
  std::int64_t first_ = INT64_MAX, last_ = INT64_MIN;
};

// Sets every track's type to its most frequent state type (ties: the first seen), sorts nothing.
void finish_track_types(Recording& recording);

}  // namespace catf::dataset
