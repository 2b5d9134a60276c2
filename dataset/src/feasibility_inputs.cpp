// feasibility_inputs (catf/dataset/feasibility_inputs.h).
#include "catf/dataset/feasibility_inputs.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <utility>

#include "catf/common/file_io.h"
#include "catf/dataset/error.h"

namespace catf::dataset {

std::optional<SceneFrame> split_scene_frame(const std::string& scene) {
  const std::size_t at = scene.rfind('@');
  if (at == std::string::npos || at + 1 == scene.size()) return std::nullopt;
  char* end = nullptr;
  const long long f = std::strtoll(scene.c_str() + at + 1, &end, 10);
  if (*end != '\0') return std::nullopt;
  return SceneFrame{scene.substr(0, at), f};
}

namespace {

bool ends_with_path(const std::string& path, const std::string& tail) {
  if (path == tail) return true;
  return path.size() > tail.size() && path.compare(path.size() - tail.size(), tail.size(), tail) == 0 &&
         path[path.size() - tail.size() - 1] == '/';
}

// Does `name` name the recording: its scene_id, or the tail of its file's path, with or without
// the extensions (catf eval --pred-out writes LOCATION/vehicle_tracks_000, the corpus's name)?
bool names(const Recording& r, const std::string& name) {
  const std::string stem_path = (std::filesystem::path(r.source).parent_path() / catf::file_stem(r.source)).string();
  return r.scene_id == name || ends_with_path(r.source, name) || ends_with_path(stem_path, name);
}

// The recording a prediction's scene names, and the file frame number: -1 when none matches.
std::pair<long, std::int64_t> scene_of(const std::string& scene, const std::vector<Recording>& recordings,
                                       const std::optional<std::int64_t>& frame_id) {
  for (std::size_t r = 0; r < recordings.size(); ++r)
    if (names(recordings[r], scene)) {
      if (!frame_id)
        throw DataError("predictions of scene '" + scene +
                        "' do not say their frame (RECORDING@FRAME, as catf eval --pred-out writes): give it (--frame)");
      return {static_cast<long>(r), *frame_id};
    }
  if (const std::optional<SceneFrame> at = split_scene_frame(scene))
    for (std::size_t r = 0; r < recordings.size(); ++r)
      if (names(recordings[r], at->recording)) return {static_cast<long>(r), at->frame};
  return {-1, 0};
}

feasibility::OrientedBox box_of(const AgentState& s) {
  return {{s.x, s.y}, s.heading, s.length > 0.0 ? s.length : kDefaultLength, s.width > 0.0 ? s.width : kDefaultWidth};
}

// Was the track slower than `speed` at every frame of the `frames` before `frame` and at it
// (observed at each)?
bool stayed(const Track& t, std::int64_t frame, std::int64_t frames, double speed) {
  for (std::int64_t f = frame - frames; f <= frame; ++f) {
    const AgentState* s = t.at(f);
    if (!s || std::hypot(s->vx, s->vy) >= speed) return false;
  }
  return true;
}

// The obstacles of recording `rec` at local frame `frame`: the agents slower than the options'
// speed at t that have stayed so for `stationary_for` seconds, or that stand off the map's road
// (parked where the map has none). An agent stopped for a few seconds is often a queue's: the
// cars behind it will move into its place once it goes.
feasibility::StationaryAgents stationary_at(const Recording& rec, std::int64_t frame, const map::GridIndex* index,
                                            const ObstacleOptions& o) {
  std::vector<feasibility::OrientedBox> boxes;
  std::vector<std::string> ids;
  const std::int64_t frames = static_cast<std::int64_t>(std::lround(o.stationary_for / rec.dt));
  if (frame >= 0 && frame < rec.frame_count)
    for (const Recording::Presence* p = rec.frame_begin(frame); p != rec.frame_end(frame); ++p) {
      const Track& t = rec.tracks[p->track];
      const AgentState& s = t.states[p->offset];
      if (std::hypot(s.vx, s.vy) >= o.stationary_speed) continue;
      if (!stayed(t, frame, frames, o.stationary_speed) && !(index && !index->drivable(s.x, s.y))) continue;
      boxes.push_back(box_of(s));
      ids.push_back(t.id);
    }
  return feasibility::StationaryAgents(std::move(boxes), std::move(ids));
}

// The obstacles an agent's collision test skips (AgentAtT::skip): its own box, those its box at t
// overlaps, and when it stands itself, its queue's on the road.
std::vector<std::uint32_t> skipped_obstacles(const feasibility::StationaryAgents& scene, const std::string& id,
                                             const AgentState& s, const map::GridIndex* index,
                                             const ObstacleOptions& o) {
  const feasibility::OrientedBox box = box_of(s);
  std::vector<std::uint32_t> skip = scene.overlapping(box);
  if (const long self = scene.find(id); self >= 0) skip.push_back(static_cast<std::uint32_t>(self));
  if (o.queue_lateral > 0.0 && std::hypot(s.vx, s.vy) < o.stationary_speed)
    for (const std::uint32_t k : scene.in_line_with(box, o.queue_lateral, o.queue_gap)) {
      const map::Point& c = scene.boxes()[k].centre;
      if (!index || index->drivable(c.x, c.y)) skip.push_back(k);
    }
  std::sort(skip.begin(), skip.end());
  skip.erase(std::unique(skip.begin(), skip.end()), skip.end());
  return skip;
}

}  // namespace

FeasibilityInputs feasibility_inputs(const feasibility::PredictionsView& predictions,
                                     const std::vector<Recording>& recordings, std::optional<std::int64_t> frame_id,
                                     const map::GridIndex* index, const ObstacleOptions& obstacles) {
  FeasibilityInputs in;
  in.agents.resize(predictions.agents.size());
  std::map<std::string, std::pair<long, std::int64_t>> scene_cache;  // scene_id -> (recording, file frame)
  std::map<std::pair<long, std::int64_t>, std::size_t> scene_index;  // -> index into in.scenes
  for (std::size_t a = 0; a < predictions.agents.size(); ++a) {
    const feasibility::AgentPrediction& p = predictions.agents[a];
    auto cached = scene_cache.find(p.scene_id);
    if (cached == scene_cache.end()) cached = scene_cache.emplace(p.scene_id, scene_of(p.scene_id, recordings, frame_id)).first;
    const auto [r, file_frame] = cached->second;
    if (r < 0) continue;
    const Recording& rec = recordings[static_cast<std::size_t>(r)];
    const std::int64_t frame = file_frame - rec.first_frame_id;
    const long track = rec.find_track(p.agent_id);
    if (track < 0) continue;
    const AgentState* s = rec.tracks[static_cast<std::size_t>(track)].at(frame);
    if (!s) continue;
    auto scene = scene_index.find({r, frame});
    if (scene == scene_index.end()) {
      scene = scene_index.emplace(std::make_pair(r, frame), in.scenes.size()).first;
      in.scenes.push_back(stationary_at(rec, frame, index, obstacles));
      in.stationary_agents += in.scenes.back().size();
    }
    feasibility::AgentAtT& at = in.agents[a];
    at.known = true;
    at.start = {{s->x, s->y}, s->vx, s->vy, true};
    const feasibility::OrientedBox box = box_of(*s);
    at.heading = s->heading;
    at.off_road = index && !index->drivable(s->x, s->y);
    at.length = box.length, at.width = box.width;
    at.vehicle = feasibility::vehicle_class_of_type(rec.type_names.at(s->type));
    const Track& tr = rec.tracks[static_cast<std::size_t>(track)];
    const std::int64_t recent = static_cast<std::int64_t>(std::lround(kOwnPlaceSeconds / rec.dt));
    for (std::int64_t f = frame - recent; f <= frame; ++f)
      if (const AgentState* h = tr.at(f)) at.own_place.push_back(box_of(*h));
    at.scene = scene->second;
    at.skip = skipped_obstacles(in.scenes[at.scene], p.agent_id, *s, index, obstacles);
    ++in.agents_with_track;
  }
  return in;
}

}  // namespace catf::dataset
