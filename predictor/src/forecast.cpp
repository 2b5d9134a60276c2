#include "forecast.h"

#include "catf/predictor/error.h"

#include <algorithm>
#include <cmath>
#include <malloc.h>

namespace catf::predictor::internal {

std::vector<AgentForecast> forecasts_from(const Features& f, const std::vector<float>& xy, const std::vector<float>& conf,
                                          std::size_t modes, std::size_t steps, const std::vector<std::size_t>* rows) {
  const std::size_t n = rows ? rows->size() : f.count;
  std::vector<AgentForecast> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t r = rows ? (*rows)[i] : i;
    AgentForecast& a = out[i];
    a.scene_id = r < f.scene_id.size() ? f.scene_id[r] : std::string();
    a.agent_id = r < f.agent_id.size() ? f.agent_id[r] : std::to_string(r);
    a.frame_id = r < f.frame_id.size() ? f.frame_id[r] : 0;
    const double px = f.pose[r * 3], py = f.pose[r * 3 + 1], th = f.pose[r * 3 + 2];
    const double c = std::cos(th), s = std::sin(th);
    a.origin = {px, py};
    a.steps = steps;
    a.confidences.resize(modes);
    a.xy.resize(modes * steps);
    double sum = 0.0;
    for (std::size_t k = 0; k < modes; ++k) sum += a.confidences[k] = conf[i * modes + k];
    for (std::size_t k = 0; k < modes; ++k) a.confidences[k] = sum > 0.0 ? a.confidences[k] / sum : 1.0 / modes;
    const float* p = xy.data() + i * modes * steps * 2;
    for (std::size_t j = 0; j < modes * steps; ++j) {
      const double x = p[2 * j], y = p[2 * j + 1];
      a.xy[j] = {px + c * x - s * y, py + s * x + c * y};
    }
  }
  return out;
}

void constant_velocity(const Features& f, std::size_t steps, std::vector<float>& xy, std::vector<float>& conf) {
  const int T = f.spec.tokens();
  xy.assign(f.count * steps * 2, 0.0f);
  conf.assign(f.count, 1.0f);
  for (std::size_t i = 0; i < f.count; ++i) {
    const float* h = f.history_of(i);
    float dx = 0.0f, dy = 0.0f;
    const float* last = h + (T - 1) * kStateSize;
    if (T >= 2 && h[(T - 2) * kStateSize + 6] > 0.0f) {
      dx = last[0] - h[(T - 2) * kStateSize];
      dy = last[1] - h[(T - 2) * kStateSize + 1];
    } else {
      // No previous state: the velocity at t over one step of 0.1 s.
      dx = last[2] * 0.1f;
      dy = last[3] * 0.1f;
    }
    float* o = xy.data() + i * steps * 2;
    for (std::size_t t = 0; t < steps; ++t) {
      o[2 * t] = last[0] + dx * static_cast<float>(t + 1);
      o[2 * t + 1] = last[1] + dy * static_cast<float>(t + 1);
    }
  }
}

namespace {

// The closest non-increasing sequence in least squares (pool adjacent violators).
std::vector<double> non_increasing(const std::vector<double>& v) {
  std::vector<double> sum, count;
  for (double x : v) {
    sum.push_back(x);
    count.push_back(1.0);
    while (sum.size() > 1 && sum.back() / count.back() > sum[sum.size() - 2] / count[count.size() - 2]) {
      sum[sum.size() - 2] += sum.back();
      count[count.size() - 2] += count.back();
      sum.pop_back();
      count.pop_back();
    }
  }
  std::vector<double> out;
  for (std::size_t b = 0; b < sum.size(); ++b) out.insert(out.end(), static_cast<std::size_t>(count[b]), sum[b] / count[b]);
  return out;
}

}  // namespace

std::vector<double> rank_confidences(const Features& f, const std::vector<float>& xy, std::size_t modes, std::size_t steps) {
  const std::size_t H = std::min(steps, static_cast<std::size_t>(std::max(f.spec.future, 0)));
  if (xy.size() < f.count * modes * steps * 2) throw PredictorError("rank_confidences: fewer hypotheses than samples");
  std::vector<double> wins(modes, 1.0);
  double samples = 0.0;
  for (std::size_t i = 0; i < f.count && H > 0; ++i) {
    const float* g = f.future_of(i);
    const std::uint8_t* avail = f.future_avail_of(i);
    std::size_t best = modes;
    double best_sum = 0.0;
    for (std::size_t k = 0; k < modes; ++k) {
      const float* p = xy.data() + (i * modes + k) * steps * 2;
      double sum = 0.0, n = 0.0;
      for (std::size_t t = 0; t < H; ++t)
        if (avail[t]) sum += std::hypot(p[2 * t] - g[2 * t], p[2 * t + 1] - g[2 * t + 1]), n += 1.0;
      if (n == 0.0) break;
      if (best == modes || sum < best_sum) best = k, best_sum = sum;
    }
    if (best == modes) continue;
    wins[best] += 1.0;
    samples += 1.0;
  }
  if (samples == 0.0) throw PredictorError("rank_confidences: no sample has a future step to compare with");
  for (double& w : wins) w /= samples + static_cast<double>(modes);
  return non_increasing(wins);
}

}  // namespace catf::predictor::internal

namespace catf::predictor {

void tune_allocator() {
  // libtorch frees and re-allocates the same sizes at every layer of every batch: keep them in
  // one heap (the header says why each).
  mallopt(M_ARENA_MAX, 1);
  mallopt(M_MMAP_MAX, 0);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
}

feasibility::Predictions to_predictions(const std::vector<AgentForecast>& forecasts) {
  feasibility::Predictions p;
  p.format = feasibility::PredictionFormat::Long;
  p.source = "catf predict";
  std::size_t total = 0;
  for (const AgentForecast& a : forecasts) total += a.xy.size();
  p.waypoints.reserve(total);
  for (const AgentForecast& a : forecasts) {
    feasibility::AgentPrediction ap;
    ap.scene_id = a.scene_id;
    ap.agent_id = a.agent_id;
    ap.steps = a.steps;
    ap.offset = p.waypoints.size();
    ap.confidences = a.confidences;
    for (std::size_t k = 0; k < a.hypotheses(); ++k) ap.modes.push_back(static_cast<int>(k));
    ap.origin = a.origin;
    ap.has_origin = true;
    p.waypoints.insert(p.waypoints.end(), a.xy.begin(), a.xy.end());
    p.agents.push_back(std::move(ap));
  }
  return p;
}

feasibility::GroundTruth to_ground_truth(const Features& f) {
  feasibility::GroundTruth g;
  g.source = "features";
  g.has_avail = true;
  const std::size_t H = static_cast<std::size_t>(f.spec.future);
  g.waypoints.reserve(f.count * H);
  g.avail.reserve(f.count * H);
  for (std::size_t i = 0; i < f.count; ++i) {
    feasibility::AgentTruth a;
    a.scene_id = i < f.scene_id.size() ? f.scene_id[i] : std::string();
    a.agent_id = i < f.agent_id.size() ? f.agent_id[i] : std::to_string(i);
    a.steps = H;
    a.offset = g.waypoints.size();
    const double px = f.pose[i * 3], py = f.pose[i * 3 + 1], th = f.pose[i * 3 + 2];
    const double c = std::cos(th), s = std::sin(th);
    const float* p = f.future_of(i);
    const std::uint8_t* av = f.future_avail_of(i);
    for (std::size_t t = 0; t < H; ++t) {
      g.waypoints.push_back({px + c * p[2 * t] - s * p[2 * t + 1], py + s * p[2 * t] + c * p[2 * t + 1]});
      g.avail.push_back(av[t]);
    }
    g.agents.push_back(std::move(a));
  }
  return g;
}

}  // namespace catf::predictor
