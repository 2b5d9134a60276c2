#include "catf/predictor/agent_metrics.h"

#include <algorithm>
#include <cmath>

#include "catf/feasibility/metrics.h"
#include "catf/predictor/error.h"

namespace catf::predictor {
namespace {

// Sums of one group's metrics, averaged at the end.
struct Sums {
  double n = 0, ade1 = 0, ade6 = 0, fde1 = 0, fde6 = 0, off = 0, waypoints = 0, stay = 0, drift = 0;
  void add(const Sums& s) {
    n += s.n, ade1 += s.ade1, ade6 += s.ade6, fde1 += s.fde1, fde6 += s.fde6;
    off += s.off, waypoints += s.waypoints, stay += s.stay, drift += s.drift;
  }
  GroupMetrics mean() const {
    GroupMetrics g;
    g.samples = static_cast<std::size_t>(n);
    if (n == 0) return g;
    g.min_ade_1 = ade1 / n, g.min_ade_6 = ade6 / n, g.min_fde_1 = fde1 / n, g.min_fde_6 = fde6 / n;
    g.offroad_rate_3 = waypoints > 0 ? off / waypoints : 0.0;
    g.stay_rate = stay / n, g.drift_m = drift / n;
    return g;
  }
};

struct Sample {
  Sums sums;
  double top_confidence = 0.0;
  bool top_closest = false;
  bool valid = false;
};

// One agent's errors: ADE and FDE of each hypothesis over the available steps of its truth
// (agent frame in `f`, hypotheses in the map frame).
Sample measure(const Features& f, std::size_t i, const feasibility::Predictions& p, const map::GridIndex* index,
               std::vector<std::size_t>& order) {
  Sample out;
  const feasibility::AgentPrediction& a = p.agents[i];
  const std::size_t H = std::min<std::size_t>(a.steps, static_cast<std::size_t>(f.spec.future));
  const double px = f.pose[3 * i], py = f.pose[3 * i + 1], c = std::cos(f.pose[3 * i + 2]), s = std::sin(f.pose[3 * i + 2]);
  const float* g = f.future_of(i);
  const std::uint8_t* avail = f.future_avail_of(i);
  std::size_t last = H;
  for (std::size_t t = 0; t < H; ++t)
    if (avail[t]) last = t;
  if (last == H || a.hypotheses() == 0) return out;
  feasibility::most_confident(a, a.hypotheses(), order);
  std::vector<double> ade(order.size()), fde(order.size());
  for (std::size_t r = 0; r < order.size(); ++r) {
    const map::Point* w = p.waypoints.data() + a.offset + order[r] * a.steps;
    double sum = 0.0, n = 0.0;
    for (std::size_t t = 0; t < H; ++t) {
      if (!avail[t]) continue;
      const double tx = px + c * g[2 * t] - s * g[2 * t + 1], ty = py + s * g[2 * t] + c * g[2 * t + 1];
      const double e = std::hypot(w[t].x - tx, w[t].y - ty);
      sum += e, n += 1.0;
      if (t == last) fde[r] = e;
    }
    ade[r] = sum / n;
    if (r < 3 && index)
      for (std::size_t t = 0; t < a.steps; ++t) out.sums.off += !index->drivable(w[t].x, w[t].y), out.sums.waypoints += 1.0;
  }
  const std::size_t k6 = std::min<std::size_t>(6, order.size());
  out.sums.n = 1.0;
  out.sums.ade1 = ade[0], out.sums.fde1 = fde[0];
  out.sums.ade6 = *std::min_element(ade.begin(), ade.begin() + static_cast<std::ptrdiff_t>(k6));
  out.sums.fde6 = *std::min_element(fde.begin(), fde.begin() + static_cast<std::ptrdiff_t>(k6));
  const map::Point end = p.waypoints[a.offset + order[0] * a.steps + a.steps - 1];
  out.sums.drift = std::hypot(end.x - px, end.y - py);
  out.sums.stay = out.sums.drift < kStayRadius ? 1.0 : 0.0;
  out.top_confidence = a.confidences[order[0]];
  out.top_closest = std::min_element(ade.begin(), ade.end()) == ade.begin();
  out.valid = true;
  return out;
}

// Judged at the last future step there is (tracks with gaps may lack the horizon's own).
bool parked(const Features& f, std::size_t i) {
  const std::size_t T = static_cast<std::size_t>(f.spec.tokens()), H = static_cast<std::size_t>(f.spec.future);
  const float* now = f.history_of(i) + (T - 1) * kStateSize;
  const std::uint8_t* avail = f.future_avail_of(i);
  std::size_t last = H;
  while (last > 0 && !avail[last - 1]) --last;
  if (last == 0 || std::hypot(now[2], now[3]) >= kParkedSpeed) return false;
  const float* end = f.future_of(i) + (last - 1) * 2;
  return std::hypot(end[0], end[1]) < kParkedDisplacement;
}

}  // namespace

AgentMetrics agent_metrics(const Features& f, const feasibility::Predictions& p, const std::vector<const map::GridIndex*>& maps) {
  if (p.agents.size() != f.count) throw PredictorError("agent_metrics: one prediction per sample is needed");
  Sums moving, still, off_map, moving_off_map;
  std::vector<double> conf(kReliabilityBins, 0.0), closest(kReliabilityBins, 0.0), count(kReliabilityBins, 0.0);
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < f.count; ++i) {
    const std::size_t m = i < f.map_id.size() ? f.map_id[i] : 0;
    const map::GridIndex* index = m < maps.size() ? maps[m] : nullptr;
    const Sample s = measure(f, i, p, index, order);
    if (!s.valid) continue;
    const bool off = index && !index->drivable(f.pose[3 * i], f.pose[3 * i + 1]);
    if (!parked(f, i)) {
      moving.add(s.sums);
      if (off) moving_off_map.add(s.sums);
    } else {
      still.add(s.sums);
      if (off) off_map.add(s.sums);
    }
    const auto bin = std::min<std::size_t>(kReliabilityBins - 1, static_cast<std::size_t>(std::max(0.0, s.top_confidence) * kReliabilityBins));
    conf[bin] += s.top_confidence, closest[bin] += s.top_closest ? 1.0 : 0.0, count[bin] += 1.0;
  }
  AgentMetrics out;
  out.moving = moving.mean(), out.parked = still.mean(), out.parked_off_map = off_map.mean();
  out.moving_off_map = moving_off_map.mean();
  const double all = moving.n + still.n;
  for (int b = 0; b < kReliabilityBins; ++b) {
    ReliabilityBin r;
    r.samples = static_cast<std::size_t>(count[b]);
    if (count[b] > 0) r.confidence = conf[b] / count[b], r.closest = closest[b] / count[b];
    if (all > 0) out.confidence_ece += count[b] / all * std::abs(r.confidence - r.closest);
    out.reliability.push_back(r);
  }
  return out;
}

std::vector<std::int8_t> top_is_closest(const Features& f, const feasibility::Predictions& p) {
  if (p.agents.size() != f.count) throw PredictorError("top_is_closest: one prediction per sample is needed");
  std::vector<std::int8_t> out(f.count, -1);
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < f.count; ++i) {
    const Sample s = measure(f, i, p, nullptr, order);
    if (s.valid) out[i] = s.top_closest ? 1 : 0;
  }
  return out;
}

}  // namespace catf::predictor
