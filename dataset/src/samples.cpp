#include "catf/dataset/samples.h"

#include "catf/dataset/error.h"
#include "catf/dataset/transform.h"

namespace catf::dataset {
namespace {

void check(const SampleOptions& o) {
  if (o.history < 0 || o.future < 0 || o.stride < 1 || o.history > 100000 || o.future > 100000)
    throw DataError("sample options: history and future must be >= 0 and stride >= 1");
}

}  // namespace

bool is_sample(const Recording& rec, std::size_t track, std::int64_t t, const SampleOptions& o) {
  const Track& tr = rec.tracks[track];
  if (!tr.has(t)) return false;
  if (!o.types.empty() && !o.types.count(rec.type_names[tr.type])) return false;
  // A benchmark case: its agents to predict at its present, with the history it has (padded as
  // a short history is).
  const bool is_case = rec.present_frame >= 0;
  if (is_case && (t != rec.present_frame || !tr.to_predict)) return false;
  if (o.window_in_recording && !is_case && t < o.history) return false;
  if (!o.partial_history && !is_case) {
    if (t - o.history < tr.first_frame) return false;
    for (std::int64_t f = t - o.history; f < t; ++f)
      if (!tr.has(f)) return false;
  }
  if (!o.partial_future) {
    if (t + o.future >= tr.end_frame()) return false;
    for (std::int64_t f = t + 1; f <= t + o.future; ++f)
      if (!tr.has(f)) return false;
  } else if (o.future > 0) {
    int present = 0;
    for (std::int64_t f = t + 1; f <= t + o.future && present < o.min_future; ++f) present += tr.has(f);
    if (present < o.min_future) return false;
  }
  return true;
}

std::vector<SampleRef> enumerate_samples(const Recording& rec, std::uint32_t index, const SampleOptions& o) {
  check(o);
  std::vector<SampleRef> out;
  for (std::size_t i = 0; i < rec.tracks.size(); ++i) {
    const Track& tr = rec.tracks[i];
    if (rec.present_frame >= 0) {  // a benchmark case: its present only, whatever the stride
      if (is_sample(rec, i, rec.present_frame, o)) out.push_back(SampleRef{index, static_cast<std::uint32_t>(i), rec.present_frame});
      continue;
    }
    // The first candidate frame of the global stride grid at or after the track's start.
    std::int64_t t = (tr.first_frame + o.stride - 1) / o.stride * o.stride;
    for (; t < tr.end_frame(); t += o.stride)
      if (is_sample(rec, i, t, o)) out.push_back(SampleRef{index, static_cast<std::uint32_t>(i), t});
  }
  return out;
}

std::vector<SampleRef> enumerate_samples(const std::vector<Recording>& recordings, const SampleOptions& o) {
  std::vector<SampleRef> out;
  for (std::size_t r = 0; r < recordings.size(); ++r) {
    std::vector<SampleRef> part = enumerate_samples(recordings[r], static_cast<std::uint32_t>(r), o);
    out.insert(out.end(), part.begin(), part.end());
  }
  return out;
}

Sample make_sample(const std::vector<Recording>& recordings, const SampleRef& ref, const SampleOptions& o) {
  check(o);
  if (ref.recording >= recordings.size()) throw DataError("sample: recording index out of range");
  const Recording& rec = recordings[ref.recording];
  if (ref.track >= rec.tracks.size()) throw DataError("sample: track index out of range");
  const Track& tr = rec.tracks[ref.track];
  const AgentState* now = tr.at(ref.frame);
  if (!now) throw DataError(rec.scene_id + ": track " + tr.id + " is not present at frame " + std::to_string(rec.first_frame_id + ref.frame));
  Sample s;
  s.ref = ref;
  s.scene_id = rec.scene_id;
  s.agent_id = tr.id;
  s.frame_id = rec.first_frame_id + ref.frame;
  s.current = *now;
  s.agent_to_map = agent_to_map(*now);
  const Eigen::Isometry2d to_agent = s.agent_to_map.inverse(Eigen::Isometry);
  const Eigen::Matrix2d rot = to_agent.linear();
  const std::size_t nh = static_cast<std::size_t>(o.history) + 1, nf = static_cast<std::size_t>(o.future);
  s.history.assign(nh, Eigen::Vector2d::Zero());
  s.history_velocity.assign(nh, Eigen::Vector2d::Zero());
  s.history_heading.assign(nh, 0.0);
  s.history_avail.assign(nh, 0);
  s.future.assign(nf, Eigen::Vector2d::Zero());
  s.future_avail.assign(nf, 0);
  for (std::size_t k = 0; k < nh; ++k) {
    const AgentState* st = tr.at(ref.frame - o.history + static_cast<std::int64_t>(k));
    if (!st) continue;
    s.history[k] = to_agent * Eigen::Vector2d(st->x, st->y);
    s.history_velocity[k] = rot * Eigen::Vector2d(st->vx, st->vy);
    s.history_heading[k] = wrap_angle(st->heading - now->heading);
    s.history_avail[k] = 1;
  }
  for (std::size_t k = 0; k < nf; ++k) {
    const AgentState* st = tr.at(ref.frame + 1 + static_cast<std::int64_t>(k));
    if (!st) continue;
    s.future[k] = to_agent * Eigen::Vector2d(st->x, st->y);
    s.future_avail[k] = 1;
  }
  return s;
}

}  // namespace catf::dataset
