#include "catf/predictor/features.h"

#include <algorithm>
#include <cmath>
#include <thread>

#include "catf/dataset/transform.h"

namespace catf::predictor {

namespace {

// A map-frame vector (dx, dy) in the frame of an agent whose heading has cosine c and sine s.
struct Vec2 {
  double x, y;
};
Vec2 into_agent_frame(double c, double s, double dx, double dy) { return {c * dx + s * dy, -s * dx + c * dy}; }

}  // namespace

FeatureSpec FeatureSpec::of(const ModelConfig& config, bool with_future) {
  FeatureSpec s;
  s.history = config.history;
  s.future = with_future ? config.future : 0;
  s.raster_size = uses_raster(config.kind) ? config.raster_size : 0;
  s.raster_resolution = config.raster_resolution;
  // A model trained on cut histories predicts agents seen for less than its history (not for
  // evaluation, whose samples have the whole history and future).
  s.partial_history = !with_future && config.partial_history > 0.0;
  s.unknown_outside_map = s.raster_size > 0 && config.unknown_outside_map;
  s.fill_history = config.history_fill;
  s.dt = config.dt;
  s.neighbours = uses_neighbours(config.kind);
  return s;
}

dataset::SampleOptions sample_options(const FeatureSpec& spec) {
  dataset::SampleOptions o;
  o.history = spec.history;
  o.future = spec.future;
  o.partial_history = spec.partial_history;
  o.partial_future = spec.partial_future && spec.future > 0;
  o.window_in_recording = o.partial_future;  // evaluation on gappy tracks (catf eval --gaps)
  o.min_future = std::max(1, (spec.future + 1) / 2);
  return o;
}

std::size_t Features::raster_bytes() const {
  return static_cast<std::size_t>(spec.raster_size) * static_cast<std::size_t>(spec.raster_size) * 3;
}

std::size_t Features::bytes() const {
  std::size_t b = (history.size() + neighbours.size() + future.size()) * sizeof(float) + raster.size() +
                  future_avail.size() + off_road.size() + pose.size() * sizeof(double) + map_id.size() * sizeof(std::uint16_t) +
                  frame_id.size() * 8;
  for (std::size_t i = 0; i < scene_id.size(); ++i) b += scene_id[i].capacity() + agent_id[i].capacity();
  return b;
}

void Features::clear() {
  count = 0;
  history.clear();
  neighbours.clear();
  raster.clear();
  future.clear();
  future_avail.clear();
  pose.clear();
  map_id.clear();
  off_road.clear();
  scene_id.clear();
  agent_id.clear();
  frame_id.clear();
}

void Features::reserve(std::size_t n) {
  history.reserve(n * spec.tokens() * kStateSize);
  if (spec.neighbours) neighbours.reserve(n * spec.tokens() * kStateSize);
  raster.reserve(n * raster_bytes());
  future.reserve(n * spec.future * 2);
  future_avail.reserve(n * spec.future);
  pose.reserve(n * 3);
  map_id.reserve(n);
  off_road.reserve(n);
  scene_id.reserve(n);
  agent_id.reserve(n);
  frame_id.reserve(n);
}

void Features::append(const Features& o, std::uint16_t map_offset) {
  if (!o.spec.same_layout(spec))
    throw PredictorError("features: cannot append features of another spec");
  count += o.count;
  history.insert(history.end(), o.history.begin(), o.history.end());
  neighbours.insert(neighbours.end(), o.neighbours.begin(), o.neighbours.end());
  raster.insert(raster.end(), o.raster.begin(), o.raster.end());
  future.insert(future.end(), o.future.begin(), o.future.end());
  future_avail.insert(future_avail.end(), o.future_avail.begin(), o.future_avail.end());
  pose.insert(pose.end(), o.pose.begin(), o.pose.end());
  for (std::uint16_t m : o.map_id) map_id.push_back(static_cast<std::uint16_t>(m + map_offset));
  off_road.resize(count - o.count, 0);  // either side may not know it: unknown is drivable
  off_road.insert(off_road.end(), o.off_road.begin(), o.off_road.end());
  off_road.resize(count, 0);
  scene_id.insert(scene_id.end(), o.scene_id.begin(), o.scene_id.end());
  agent_id.insert(agent_id.end(), o.agent_id.begin(), o.agent_id.end());
  frame_id.insert(frame_id.end(), o.frame_id.begin(), o.frame_id.end());
}

Features Features::subset(const std::vector<std::size_t>& rows) const {
  Features out{spec};
  out.reserve(rows.size());
  const std::size_t T = static_cast<std::size_t>(spec.tokens()) * kStateSize, H = static_cast<std::size_t>(spec.future);
  const std::size_t R = raster_bytes();
  const auto copy = [](auto& to, const auto& from, std::size_t row, std::size_t width) {
    to.insert(to.end(), from.begin() + static_cast<std::ptrdiff_t>(row * width),
              from.begin() + static_cast<std::ptrdiff_t>((row + 1) * width));
  };
  for (std::size_t r : rows) {
    if (r >= count) throw PredictorError("features: subset row out of range");
    copy(out.history, history, r, T);
    if (spec.neighbours) copy(out.neighbours, neighbours, r, T);
    if (R && !raster.empty()) copy(out.raster, raster, r, R);
    if (H && !future.empty()) {
      copy(out.future, future, r, 2 * H);
      copy(out.future_avail, future_avail, r, H);
    }
    copy(out.pose, pose, r, 3);
    out.map_id.push_back(map_id.empty() ? 0 : map_id[r]);
    out.off_road.push_back(r < off_road.size() ? off_road[r] : 0);
    out.scene_id.push_back(scene_id[r]);
    out.agent_id.push_back(agent_id[r]);
    out.frame_id.push_back(frame_id[r]);
  }
  out.count = rows.size();
  return out;
}

MapContext::MapContext(const map::DrivableMap* map, const map::GridIndex& index, const FeatureSpec& spec)
    : map_(map), index_(&index) {
  if (spec.raster_size > 0) {
    // The static layer at half the raster's pixel size (at most 0.25 m finer than needed), so
    // the warp into the agent's raster averages instead of skipping thin lane lines.
    dataset::MapLayerOptions layer;
    layer.resolution = std::max(0.25, spec.raster_resolution / 2.0);
    layer.resolution = std::min(layer.resolution, spec.raster_resolution);
    if (spec.unknown_outside_map) layer.colors.unmapped = kUnmappedColour;
    dataset::RasterOptions raster;
    raster.width = raster.height = spec.raster_size;
    raster.resolution = spec.raster_resolution;
    rasterizer_ = std::make_unique<dataset::Rasterizer>(dataset::MapLayer::build(map, index, layer), raster);
  }
}

void history_features(const dataset::Track& track, std::int64_t frame, int history, float* out, double pose[3]) {
  const dataset::AgentState* now = track.at(frame);
  if (!now) throw PredictorError("features: track " + track.id + " is not present at its frame");
  const double c = std::cos(now->heading), s = std::sin(now->heading);
  for (int k = 0; k <= history; ++k) {
    float* o = out + k * kStateSize;
    const dataset::AgentState* st = track.at(frame - history + k);
    if (!st) {
      std::fill(o, o + kStateSize, 0.0f);
      continue;
    }
    const Vec2 p = into_agent_frame(c, s, st->x - now->x, st->y - now->y);
    const Vec2 v = into_agent_frame(c, s, st->vx, st->vy);
    o[0] = static_cast<float>(p.x);
    o[1] = static_cast<float>(p.y);
    o[2] = static_cast<float>(v.x);
    o[3] = static_cast<float>(v.y);
    const double rel = dataset::wrap_angle(st->heading - now->heading);
    o[4] = static_cast<float>(std::sin(rel));
    o[5] = static_cast<float>(std::cos(rel));
    o[6] = 1.0f;
  }
  pose[0] = now->x;
  pose[1] = now->y;
  pose[2] = now->heading;
}

void fill_history(float* h, int tokens, double dt) {
  int first = 0;
  while (first < tokens && h[first * kStateSize + kStateSize - 1] < 0.5f) ++first;
  if (first == tokens) return;
  const float* f = h + first * kStateSize;
  for (int k = 0; k < first; ++k) {  // before the first observation: back at its velocity
    float* o = h + k * kStateSize;
    const float back = static_cast<float>((first - k) * dt);
    o[0] = f[0] - f[2] * back, o[1] = f[1] - f[3] * back;
    std::copy(f + 2, f + kStateSize, o + 2);
  }
  int prev = first;
  for (int k = first + 1; k < tokens; ++k) {
    if (h[k * kStateSize + kStateSize - 1] < 0.5f) continue;
    const float* a = h + prev * kStateSize;
    const float* b = h + k * kStateSize;
    for (int j = prev + 1; j < k; ++j) {  // a hole: linear between its neighbours
      float* o = h + j * kStateSize;
      const float w = static_cast<float>(j - prev) / static_cast<float>(k - prev);
      for (int c = 0; c < 6; ++c) o[c] = a[c] + w * (b[c] - a[c]);
      const float norm = std::hypot(o[4], o[5]);
      if (norm > 1e-6f) o[4] /= norm, o[5] /= norm;
      else o[4] = b[4], o[5] = b[5];
      o[6] = 1.0f;
    }
    prev = k;
  }
}

void neighbour_features(const dataset::Recording& recording, std::size_t track, std::int64_t frame, int history,
                        float* out) {
  const dataset::Track& self = recording.tracks.at(track);
  const dataset::AgentState* now = self.at(frame);
  if (!now) throw PredictorError("features: track " + self.id + " is not present at its frame");
  const double c = std::cos(now->heading), s = std::sin(now->heading), r2 = kNeighbourRadius * kNeighbourRadius;
  std::fill(out, out + static_cast<std::ptrdiff_t>(history + 1) * kStateSize, 0.0f);
  for (int k = 0; k <= history; ++k) {
    const std::int64_t f = frame - history + k;
    const dataset::AgentState* me = self.at(f);
    if (!me) continue;
    double sum[kStateSize] = {};
    for (const auto* p = recording.frame_begin(f); p != recording.frame_end(f); ++p) {
      if (p->track == track) continue;
      const dataset::AgentState& o = recording.tracks[p->track].states[p->offset];
      const double dx = o.x - me->x, dy = o.y - me->y;
      if (dx * dx + dy * dy > r2) continue;
      const Vec2 d = into_agent_frame(c, s, dx, dy), v = into_agent_frame(c, s, o.vx - me->vx, o.vy - me->vy);
      const double rel = dataset::wrap_angle(o.heading - now->heading);
      sum[0] += d.x;
      sum[1] += d.y;
      sum[2] += v.x;
      sum[3] += v.y;
      sum[4] += std::sin(rel);
      sum[5] += std::cos(rel);
      sum[6] += 1.0;
    }
    for (int j = 0; j < kStateSize; ++j) out[k * kStateSize + j] = static_cast<float>(sum[j]);
  }
}

void append_features(Features& out, const std::vector<dataset::Recording>& recordings,
                     const std::vector<dataset::SampleRef>& refs, const MapContext& context, std::uint16_t map_id,
                     unsigned threads) {
  const FeatureSpec& spec = out.spec;
  if (spec.raster_size > 0 && !context.rasterizer())
    throw PredictorError("features: the spec has a raster but the map context was built without one");
  if (spec.raster_size > 0 && context.rasterizer()->options().width != spec.raster_size)
    throw PredictorError("features: the map context's raster size differs from the spec's");
  const std::size_t n = refs.size(), first = out.count;
  const std::size_t tokens = static_cast<std::size_t>(spec.tokens());
  const std::size_t steps = static_cast<std::size_t>(spec.future);
  out.count += n;
  out.history.resize(out.count * tokens * kStateSize);
  if (spec.neighbours) out.neighbours.resize(out.count * tokens * kStateSize);
  out.raster.resize(out.count * out.raster_bytes());
  out.future.resize(out.count * steps * 2);
  out.future_avail.resize(out.count * steps);
  out.pose.resize(out.count * 3);
  out.map_id.resize(out.count, map_id);
  out.off_road.resize(out.count, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const dataset::SampleRef& ref = refs[i];
    if (ref.recording >= recordings.size() || ref.track >= recordings[ref.recording].tracks.size())
      throw PredictorError("features: sample reference out of range");
    const dataset::Recording& rec = recordings[ref.recording];
    const dataset::Track& track = rec.tracks[ref.track];
    const std::size_t row = first + i;
    history_features(track, ref.frame, spec.history, out.history.data() + row * tokens * kStateSize,
                     out.pose.data() + row * 3);
    if (spec.fill_history) fill_history(out.history.data() + row * tokens * kStateSize, static_cast<int>(tokens), spec.dt);
    if (spec.neighbours)
      neighbour_features(rec, ref.track, ref.frame, spec.history, out.neighbours.data() + row * tokens * kStateSize);
    const double* pose = out.pose.data() + row * 3;
    out.off_road[row] = context.index().drivable(pose[0], pose[1]) ? 0 : 1;
    const double c = std::cos(pose[2]), s = std::sin(pose[2]);
    for (std::size_t k = 0; k < steps; ++k) {
      const dataset::AgentState* st = track.at(ref.frame + 1 + static_cast<std::int64_t>(k));
      float* f = out.future.data() + (row * steps + k) * 2;
      if (!st) {
        f[0] = f[1] = 0.0f;
        out.future_avail[row * steps + k] = 0;
        continue;
      }
      const Vec2 p = into_agent_frame(c, s, st->x - pose[0], st->y - pose[1]);
      f[0] = static_cast<float>(p.x);
      f[1] = static_cast<float>(p.y);
      out.future_avail[row * steps + k] = 1;
    }
    out.scene_id.push_back(rec.scene_id);
    out.agent_id.push_back(track.id);
    out.frame_id.push_back(rec.first_frame_id + ref.frame);
  }
  if (spec.raster_size == 0 || n == 0) return;
  const dataset::Rasterizer& rasterizer = *context.rasterizer();
  const std::size_t bytes = out.raster_bytes();
  unsigned workers = threads ? threads : std::max(1u, std::thread::hardware_concurrency());
  workers = static_cast<unsigned>(std::min<std::size_t>(workers, (n + 63) / 64));
  const auto work = [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i)
      rasterizer.render(recordings[refs[i].recording], refs[i].track, refs[i].frame,
                        out.raster.data() + (first + i) * bytes);
  };
  if (workers <= 1) {
    work(0, n);
    return;
  }
  std::vector<std::thread> pool;
  for (unsigned w = 0; w < workers; ++w) pool.emplace_back(work, n * w / workers, n * (w + 1) / workers);
  for (std::thread& t : pool) t.join();
}

namespace {

// Who counts as an agent at a frame: enough history for the spec, the future not needed.
dataset::SampleOptions agent_rule(const FeatureSpec& spec) {
  dataset::SampleOptions o = sample_options(spec);
  o.future = 0;
  o.partial_future = false;
  o.window_in_recording = false;  // a live log is predicted from its first frame on
  return o;
}

}  // namespace

std::vector<dataset::SampleRef> agents_at_frame(const dataset::Recording& recording, std::uint32_t recording_index,
                                                std::int64_t frame, const FeatureSpec& spec) {
  std::vector<dataset::SampleRef> out;
  if (frame < 0 || frame >= recording.frame_count) return out;
  const dataset::SampleOptions o = agent_rule(spec);
  for (std::size_t i = 0; i < recording.tracks.size(); ++i)
    if (dataset::is_sample(recording, i, frame, o))
      out.push_back(dataset::SampleRef{recording_index, static_cast<std::uint32_t>(i), frame});
  return out;
}

std::int64_t busiest_frame(const dataset::Recording& recording, const FeatureSpec& spec) {
  // Agents with their whole history first: a model that takes short histories would otherwise
  // choose the recording's first frame, where every agent has just appeared.
  dataset::SampleOptions o = agent_rule(spec);
  o.partial_history = false;
  for (int pass = 0; pass < 2; ++pass) {
    std::int64_t best = -1;
    std::size_t most = 0;
    for (std::int64_t f = 0; f < recording.frame_count; ++f) {  // only the tracks present at f
      std::size_t n = 0;
      for (const dataset::Recording::Presence* p = recording.frame_begin(f); p != recording.frame_end(f); ++p)
        n += dataset::is_sample(recording, p->track, f, o);
      if (n > most) most = n, best = f;
    }
    if (best >= 0 || !spec.partial_history) return best;
    o.partial_history = true;  // no agent has it anywhere: the frame with the most agents at all
  }
  return -1;
}

}  // namespace catf::predictor
