#include "catf/dataset/tracks.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "catf/dataset/error.h"
#include "catf/dataset/transform.h"

namespace catf::dataset {

Track assemble_track(std::string id, const std::vector<Observation>& obs, double dt) {
  Track t;
  t.id = std::move(id);
  if (obs.empty()) return t;
  t.first_frame = obs.front().frame;
  const std::size_t n = static_cast<std::size_t>(obs.back().frame - t.first_frame + 1);
  t.states.assign(n, AgentState{});
  t.present.assign(n, 0);
  for (const Observation& o : obs) {
    const std::size_t k = static_cast<std::size_t>(o.frame - t.first_frame);
    t.states[k] = o.state;
    t.present[k] = 1;
  }
  for (const Observation& o : obs) {
    const std::size_t k = static_cast<std::size_t>(o.frame - t.first_frame);
    AgentState& s = t.states[k];
    if (!o.has_velocity) {
      const std::size_t a = (k > 0 && t.present[k - 1]) ? k - 1 : k, b = (k + 1 < n && t.present[k + 1]) ? k + 1 : k;
      if (b > a) {
        s.vx = (t.states[b].x - t.states[a].x) / (dt * static_cast<double>(b - a));
        s.vy = (t.states[b].y - t.states[a].y) / (dt * static_cast<double>(b - a));
      }
    }
    if (!o.has_heading) {
      const double speed = std::hypot(s.vx, s.vy);
      s.heading = speed > 0.2 ? std::atan2(s.vy, s.vx) : (k > 0 && t.present[k - 1] ? t.states[k - 1].heading : 0.0);
    }
  }
  return t;
}

std::size_t Track::observed() const {
  return static_cast<std::size_t>(std::count(present.begin(), present.end(), std::uint8_t{1}));
}

std::uint16_t Recording::intern_type(const std::string& name) {
  for (std::size_t i = 0; i < type_names.size(); ++i)
    if (type_names[i] == name) return static_cast<std::uint16_t>(i);
  if (type_names.size() >= 65535) throw DataError(source + ": more than 65535 agent types");
  type_names.push_back(name);
  return static_cast<std::uint16_t>(type_names.size() - 1);
}

long Recording::find_track(const std::string& id) const {
  for (std::size_t i = 0; i < tracks.size(); ++i)
    if (tracks[i].id == id) return static_cast<long>(i);
  return -1;
}

std::int64_t SpanBudget::allowed(std::size_t rows) const {
  return 64 * static_cast<std::int64_t>(std::min<std::size_t>(rows, std::size_t{1} << 40)) + (std::int64_t{1} << 20);
}

std::string SpanBudget::where(std::size_t line) const { return line ? source_ + ":" + std::to_string(line) : source_; }

void SpanBudget::track(const std::string& id, std::int64_t first, std::int64_t last, std::size_t rows, std::size_t line) {
  // Differences as unsigned: frame ids are the file's, and may be far apart.
  if (last < first || static_cast<std::uint64_t>(last) - static_cast<std::uint64_t>(first) >= (std::uint64_t{1} << 40))
    throw DataError(where(line) + ": track " + id + " spans more than 2^40 frames");
  const std::int64_t span = last - first + 1;
  if (span > allowed(rows))
    throw DataError(where(line) + ": track " + id + " spans " + std::to_string(span) + " frames with " +
                    std::to_string(rows) + " rows; at most " + std::to_string(allowed(rows)) +
                    " (64 a row and 2^20 more) are read");
  rows_ += rows;
  spans_ += span;
  first_ = std::min(first_, first);
  last_ = std::max(last_, last);
  if (spans_ > allowed(rows_))
    throw DataError(where(line) + ": the tracks up to " + id + " span " + std::to_string(spans_) + " frames in all with " +
                    std::to_string(rows_) + " rows; at most " + std::to_string(allowed(rows_)) +
                    " (64 a row and 2^20 more) are read");
}

void SpanBudget::recording(std::int64_t lo, std::int64_t hi) const {
  if (hi < lo) return;
  const std::uint64_t span = static_cast<std::uint64_t>(hi) - static_cast<std::uint64_t>(lo) + 1;
  if (span > static_cast<std::uint64_t>(allowed(rows_)))
    throw DataError(source_ + ": its frames span " + std::to_string(span) + " frames with " + std::to_string(rows_) +
                    " rows; at most " + std::to_string(allowed(rows_)) + " (64 a row and 2^20 more) are read");
}

std::pair<std::int64_t, std::int64_t> SpanBudget::tracks_frames() const {
  recording(first_, last_);
  return {first_, last_};
}

void Recording::index_frames() {
  for (const Track& t : tracks)
    if (t.first_frame < 0 || t.end_frame() > frame_count || t.present.size() != t.states.size())
      throw DataError(source + ": track " + t.id + " lies outside the recording's " + std::to_string(frame_count) +
                      " frames or has a presence mask of the wrong size");
  frame_start_.assign(static_cast<std::size_t>(std::max<std::int64_t>(frame_count, 0)) + 1, 0);
  for (const Track& t : tracks)
    for (std::size_t k = 0; k < t.states.size(); ++k)
      if (t.present[k]) ++frame_start_[static_cast<std::size_t>(t.first_frame) + k + 1];
  std::partial_sum(frame_start_.begin(), frame_start_.end(), frame_start_.begin());
  presence_.assign(frame_start_.back(), Presence{0, 0});
  std::vector<std::size_t> fill(frame_start_.begin(), frame_start_.end() - 1);
  for (std::size_t i = 0; i < tracks.size(); ++i) {
    const Track& t = tracks[i];
    for (std::size_t k = 0; k < t.states.size(); ++k)
      if (t.present[k])
        presence_[fill[static_cast<std::size_t>(t.first_frame) + k]++] =
            Presence{static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(k)};
  }
}

void finish_track_types(Recording& recording) {
  std::vector<std::size_t> count(recording.type_names.size());
  std::vector<std::size_t> first_seen(recording.type_names.size());
  for (Track& t : recording.tracks) {
    std::fill(count.begin(), count.end(), 0);
    std::fill(first_seen.begin(), first_seen.end(), static_cast<std::size_t>(-1));
    for (std::size_t k = 0; k < t.states.size(); ++k) {
      if (!t.present[k]) continue;
      const std::uint16_t ty = t.states[k].type;
      if (count[ty]++ == 0) first_seen[ty] = k;
    }
    std::size_t best = 0;
    for (std::size_t ty = 1; ty < count.size(); ++ty)
      if (count[ty] > count[best] || (count[ty] == count[best] && count[ty] > 0 && first_seen[ty] < first_seen[best]))
        best = ty;
    t.type = static_cast<std::uint16_t>(best);
  }
}

double wrap_angle(double a) {
  a = std::remainder(a, 2.0 * M_PI);  // [-pi, pi]
  return a <= -M_PI ? a + 2.0 * M_PI : a;
}

}  // namespace catf::dataset
