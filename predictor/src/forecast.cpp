#include "forecast.h"

#include "catf/dataset/feasibility_inputs.h"
#include "catf/predictor/error.h"
#include "stationary.h"

#include <algorithm>
#include <cmath>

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

// The closest non-increasing sequence in weighted least squares (pool adjacent violators);
// weights must be positive.
std::vector<double> non_increasing(const std::vector<double>& v, const std::vector<double>& weight) {
  struct Run {
    double sum, weight;
    std::size_t n;
    double mean() const { return sum / weight; }
  };
  std::vector<Run> runs;
  for (std::size_t k = 0; k < v.size(); ++k) {
    runs.push_back({v[k] * weight[k], weight[k], 1});
    while (runs.size() > 1 && runs.back().mean() > runs[runs.size() - 2].mean()) {
      Run& prev = runs[runs.size() - 2];
      prev.sum += runs.back().sum;
      prev.weight += runs.back().weight;
      prev.n += runs.back().n;
      runs.pop_back();
    }
  }
  std::vector<double> out;
  for (const Run& r : runs) out.insert(out.end(), r.n, r.mean());
  return out;
}

}  // namespace

std::size_t closest_hypothesis(const Features& f, std::size_t i, const float* xy, std::size_t modes, std::size_t steps) {
  const std::size_t H = std::min(steps, static_cast<std::size_t>(std::max(f.spec.future, 0)));
  const float* g = f.future_of(i);
  const std::uint8_t* avail = f.future_avail_of(i);
  std::size_t best = modes;
  double best_sum = 0.0;
  for (std::size_t k = 0; k < modes && H > 0; ++k) {
    const float* p = xy + k * steps * 2;
    double sum = 0.0, n = 0.0;
    for (std::size_t t = 0; t < H; ++t)
      if (avail[t]) sum += std::hypot(p[2 * t] - g[2 * t], p[2 * t + 1] - g[2 * t + 1]), n += 1.0;
    if (n == 0.0) break;
    if (best == modes || sum < best_sum) best = k, best_sum = sum;
  }
  return best;
}

std::vector<double> rank_confidences(const Features& f, const std::vector<float>& xy, std::size_t modes, std::size_t steps) {
  if (xy.size() < f.count * modes * steps * 2) throw PredictorError("rank_confidences: fewer hypotheses than samples");
  std::vector<double> wins(modes, 1.0);
  double samples = 0.0;
  for (std::size_t i = 0; i < f.count; ++i) {
    const std::size_t best = closest_hypothesis(f, i, xy.data() + i * modes * steps * 2, modes, steps);
    if (best == modes) continue;
    wins[best] += 1.0;
    samples += 1.0;
  }
  if (samples == 0.0) throw PredictorError("rank_confidences: no sample has a future step to compare with");
  for (double& w : wins) w /= samples + static_cast<double>(modes);
  return non_increasing(wins, std::vector<double>(modes, 1.0));
}

std::vector<double> top_confidences(const Features& f, const std::vector<float>& xy, const std::vector<float>& mass,
                                    std::size_t modes, std::size_t steps, double dt) {
  if (xy.size() < f.count * modes * steps * 2 || mass.size() < f.count * modes)
    throw PredictorError("top_confidences: fewer hypotheses than samples");
  const std::size_t bins = static_cast<std::size_t>(kConfidenceBins), classes = static_cast<std::size_t>(kConfidenceClasses);
  std::vector<double> first(bins * classes, 0.0), all(bins * classes, 0.0);
  for (std::size_t i = 0; i < f.count; ++i) {
    const std::size_t best = closest_hypothesis(f, i, xy.data() + i * modes * steps * 2, modes, steps);
    if (best == modes) continue;
    const double raw = static_cast<double>(mass[i * modes]);
    const double m = raw >= 0.0 ? std::min(raw, 1.0) : 0.0;  // NaN counts as 0
    const std::size_t bin = std::min(bins - 1, static_cast<std::size_t>(m * static_cast<double>(bins))) +
                            bins * static_cast<std::size_t>(speed_class(history_speed(f.history_of(i), f.spec.tokens(), dt)));
    all[bin] += 1.0;
    first[bin] += best == 0 ? 1.0 : 0.0;
  }
  // Per class, Laplace-smoothed rates made non-decreasing in the mass (the reverse of the
  // non-increasing fit of the reversed bins), each bin weighing its samples (an empty one next
  // to nothing).
  std::vector<double> out;
  for (std::size_t c = 0; c < classes; ++c) {
    std::vector<double> rate(bins), weight(bins);
    for (std::size_t b = 0; b < bins; ++b) {
      rate[bins - 1 - b] = (first[c * bins + b] + 1.0) / (all[c * bins + b] + 2.0);
      weight[bins - 1 - b] = std::max(all[c * bins + b], 1e-6);
    }
    std::vector<double> fit = non_increasing(rate, weight);
    out.insert(out.end(), fit.rbegin(), fit.rend());
  }
  return out;
}

}  // namespace catf::predictor::internal

namespace catf::predictor {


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

std::vector<feasibility::AgentAtT> agents_at_t(const Features& f) {
  constexpr double kLength = dataset::kDefaultLength, kWidth = dataset::kDefaultWidth;  // no extents in features
  std::vector<feasibility::AgentAtT> out(f.count);
  const int T = f.spec.tokens();
  for (std::size_t i = 0; i < f.count; ++i) {
    feasibility::AgentAtT& a = out[i];
    const double px = f.pose[i * 3], py = f.pose[i * 3 + 1], th = f.pose[i * 3 + 2];
    const double c = std::cos(th), s = std::sin(th);
    const float* h = f.history_of(i);
    const float* now = h + (T - 1) * kStateSize;  // x, y, vx, vy, sin, cos, observed
    a.known = true;
    a.start = {{px, py}, c * now[2] - s * now[3], s * now[2] + c * now[3], true};
    a.heading = th;
    a.length = kLength, a.width = kWidth;
    a.off_road = i < f.off_road.size() && f.off_road[i] != 0;
    for (int k = 0; k < T; ++k) {
      const float* st = h + k * kStateSize;
      if (st[6] == 0.0f) continue;
      const map::Point p{px + c * st[0] - s * st[1], py + s * st[0] + c * st[1]};
      a.own_place.push_back({p, th + std::atan2(st[4], st[5]), kLength, kWidth});
    }
  }
  return out;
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
