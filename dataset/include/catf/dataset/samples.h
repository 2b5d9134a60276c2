// Samples for training and evaluation: agent i at frame t with h history frames (t-h..t) and
// H future frames (t+1..t+H), in the agent-centric frame at t.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <set>
#include <string>
#include <vector>

#include "catf/dataset/error.h"
#include "catf/dataset/tracks.h"

namespace catf::dataset {

struct SampleOptions {
  int history = 10;   // frames before t: states t-history..t (10 = 1 s at 10 Hz, 11 states)
  int future = 50;    // frames after t: t+1..t+future (50 = 5 s at 10 Hz)
  int stride = 10;    // candidate frames t = 0, stride, 2 stride, ... from the recording's first frame
  // By default the agent must be present in every one of the history + 1 + future frames.
  // partial_future: future frames may be missing (future_avail says which), at least
  // min_future of them present. partial_history likewise for history frames (t itself always).
  bool partial_future = false;
  bool partial_history = false;
  // The history window t-history..t lies inside the recording (t >= history), whatever of it
  // the agent's own track has. Evaluation on gappy tracks (catf eval --gaps) predicts only
  // where the recording has its history, as Waymo's protocol predicts at its 11th frame: at a
  // recording's first frames every agent lacks a past because recording began, not because
  // perception missed it.
  bool window_in_recording = false;
  int min_future = 1;
  std::set<std::string> types;  // only agents of these types (Track::type); empty: all
};

struct SampleRef {
  std::uint32_t recording = 0;  // index into the recordings vector
  std::uint32_t track = 0;      // index into that recording's tracks
  std::int64_t frame = 0;       // local frame t
};

struct Sample {
  SampleRef ref;
  std::string scene_id, agent_id;
  std::int64_t frame_id = 0;            // the file's frame number of t
  AgentState current;                   // the agent at t, map frame
  Eigen::Isometry2d agent_to_map;       // agent frame at t -> map frame
  // history.size() == history + 1 (oldest first, t last); future.size() == future (t+1 first).
  // Positions and velocities in the agent frame; headings relative to the heading at t.
  std::vector<Eigen::Vector2d> history, history_velocity, future;
  std::vector<double> history_heading;
  std::vector<std::uint8_t> history_avail, future_avail;  // 1 where observed (else zeros)
};

// Every sample of the recordings under the options, in order of recording, track, frame.
std::vector<SampleRef> enumerate_samples(const std::vector<Recording>& recordings, const SampleOptions& options = {});
std::vector<SampleRef> enumerate_samples(const Recording& recording, std::uint32_t recording_index,
                                         const SampleOptions& options = {});
// Is (track, frame) a sample under the options (stride aside)?
bool is_sample(const Recording& recording, std::size_t track, std::int64_t frame, const SampleOptions& options);

Sample make_sample(const std::vector<Recording>& recordings, const SampleRef& ref, const SampleOptions& options = {});

}  // namespace catf::dataset
