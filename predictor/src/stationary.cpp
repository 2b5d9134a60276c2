#include "stationary.h"

#include <cmath>

#include "catf/common/random.h"

namespace catf::predictor::internal {

double history_speed(const float* states, int tokens, double dt) {
  const float* now = states + (tokens - 1) * kStateSize;
  for (int k = 0; k + 1 < tokens; ++k) {
    const float* s = states + k * kStateSize;
    if (s[6] == 0.0f) continue;  // not observed
    const double seconds = (tokens - 1 - k) * dt;
    return std::hypot(s[0] - now[0], s[1] - now[1]) / seconds;
  }
  return std::hypot(now[2], now[3]);
}

int stay_bin(double speed) {
  for (std::size_t b = 0; b < kStayBinEnds.size(); ++b)
    if (speed < kStayBinEnds[b]) return static_cast<int>(b);
  return -1;
}

int stay_entry(double speed, bool off_road) {
  const int bin = stay_bin(speed);
  return bin < 0 ? -1 : bin + (off_road ? static_cast<int>(kStayBinEnds.size()) : 0);
}

int speed_class(double speed) {
  int c = 0;
  while (c < static_cast<int>(kConfidenceSpeedEnds.size()) && speed >= kConfidenceSpeedEnds[static_cast<std::size_t>(c)]) ++c;
  return c;
}

std::vector<double> history_speeds(const float* history, std::size_t agents, int tokens, double dt) {
  std::vector<double> s(agents);
  for (std::size_t i = 0; i < agents; ++i) s[i] = history_speed(history + i * tokens * kStateSize, tokens, dt);
  return s;
}

std::vector<double> stay_weights(const std::vector<double>& speeds, const std::uint8_t* off_road, const ModelConfig& c) {
  std::vector<double> w(speeds.size(), 0.0);
  if (c.stay_probabilities.empty()) return w;
  for (std::size_t i = 0; i < speeds.size(); ++i) {
    const int entry = stay_entry(speeds[i], off_road && off_road[i]);
    if (entry >= 0) w[i] = c.stay_probabilities[static_cast<std::size_t>(entry)];
  }
  return w;
}

Features with_jitter(const Features& f, double sigma, std::uint64_t seed) {
  Features out = f;
  Rng rng(seed);
  const int T = f.spec.tokens();
  for (std::size_t i = 0; i < f.count; ++i) {
    float* s = out.history.data() + i * T * kStateSize;
    const double nx = sigma * rng.normal(), ny = sigma * rng.normal();  // the present's own error
    for (int k = 0; k + 1 < T; ++k) {
      float* o = s + k * kStateSize;
      if (o[6] == 0.0f) continue;
      o[0] += static_cast<float>(sigma * rng.normal() - nx);
      o[1] += static_cast<float>(sigma * rng.normal() - ny);
    }
  }
  return out;
}

bool stayed(const Features& f, std::size_t i, double radius) {
  const float* xy = f.future_of(i);
  const std::uint8_t* avail = f.future_avail_of(i);
  bool any = false;
  for (int t = 0; t < f.spec.future; ++t) {
    if (!avail[t]) continue;
    any = true;
    if (std::hypot(xy[2 * t], xy[2 * t + 1]) > radius) return false;
  }
  return any;
}

std::vector<double> measure_stay_probabilities(const Features& f, double dt) {
  std::vector<double> stay(2 * kStayBinEnds.size(), 0.0), all(2 * kStayBinEnds.size(), 0.0);
  for (std::size_t i = 0; i < f.count; ++i) {
    const bool off = i < f.off_road.size() && f.off_road[i];
    const int entry = stay_entry(history_speed(f.history_of(i), f.spec.tokens(), dt), off);
    if (entry < 0) continue;
    all[static_cast<std::size_t>(entry)] += 1.0;
    stay[static_cast<std::size_t>(entry)] += stayed(f, i) ? 1.0 : 0.0;
  }
  std::vector<double> q(all.size());
  for (std::size_t b = 0; b < q.size(); ++b) q[b] = (stay[b] + 1.0) / (all[b] + 2.0);
  return q;
}

}  // namespace catf::predictor::internal
