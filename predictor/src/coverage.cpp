#include "coverage.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "stationary.h"

namespace catf::predictor::internal {

using torch::Tensor;

namespace {

// D(m, j): the mean displacement between hypotheses m and j of one agent (M x H x 2 floats).
void pairwise_displacement(const float* t, std::int64_t M, std::int64_t H, std::vector<double>& d) {
  d.assign(static_cast<std::size_t>(M * M), 0.0);
  for (std::int64_t m = 0; m < M; ++m)
    for (std::int64_t j = m + 1; j < M; ++j) {
      const float* a = t + m * H * 2;
      const float* e = t + j * H * 2;
      // sqrt rather than hypot (no overflow at these magnitudes; hypot's care made it most of
      // an ensemble's inference time).
      float sum = 0.0f;
      for (std::int64_t h = 0; h < H; ++h) {
        const float dx = a[2 * h] - e[2 * h], dy = a[2 * h + 1] - e[2 * h + 1];
        sum += std::sqrt(dx * dx + dy * dy);
      }
      d[static_cast<std::size_t>(m * M + j)] = d[static_cast<std::size_t>(j * M + m)] = static_cast<double>(sum) / static_cast<double>(H);
    }
}

double rank_confidence(const CoverageOptions& o, std::size_t s, std::size_t k) {
  return o.rank_confidences.empty() ? 2.0 * static_cast<double>(k - s) / static_cast<double>(k * (k + 1))
                                    : o.rank_confidences[s];
}

// One agent: the k chosen among M candidates (trajectories t, weights p), and their masses;
// candidate `first` (when >= 0) is chosen first whatever it costs.
void choose(const float* t, const std::vector<double>& p, std::int64_t M, std::int64_t H, std::int64_t k, double cap,
            std::int64_t first, std::vector<double>& d, std::vector<std::int64_t>& chosen, std::vector<double>& mass) {
  pairwise_displacement(t, M, H, d);
  const auto capped = [&](std::int64_t m, std::int64_t j) {
    const double v = d[static_cast<std::size_t>(m * M + j)];
    return cap > 0.0 ? std::min(v, cap) : v;
  };
  std::vector<double> nearest(static_cast<std::size_t>(M), std::numeric_limits<double>::infinity());
  std::vector<char> taken(static_cast<std::size_t>(M), 0);
  chosen.clear();
  for (std::int64_t s = 0; s < k; ++s) {
    // The expected distance from the mixture to its nearest chosen hypothesis, were m added.
    const bool given = s == 0 && first >= 0;
    std::int64_t best = given ? first : -1;
    double best_cost = std::numeric_limits<double>::infinity();
    for (std::int64_t m = 0; m < M; ++m) {
      if (given) break;
      if (taken[static_cast<std::size_t>(m)]) continue;
      double cost = 0.0;
      for (std::int64_t j = 0; j < M; ++j) cost += p[static_cast<std::size_t>(j)] * std::min(nearest[static_cast<std::size_t>(j)], capped(m, j));
      if (best < 0 || cost < best_cost) best = m, best_cost = cost;
    }
    if (best < 0) break;  // not reached: the caller checks k <= M
    taken[static_cast<std::size_t>(best)] = 1;
    for (std::int64_t j = 0; j < M; ++j)
      nearest[static_cast<std::size_t>(j)] = std::min(nearest[static_cast<std::size_t>(j)], capped(best, j));
    chosen.push_back(best);
  }
  mass.assign(static_cast<std::size_t>(k), 0.0);
  for (std::int64_t j = 0; j < M; ++j) {
    std::size_t owner = 0;
    for (std::size_t s = 1; s < chosen.size(); ++s)
      if (d[static_cast<std::size_t>(chosen[s] * M + j)] < d[static_cast<std::size_t>(chosen[owner] * M + j)]) owner = s;
    mass[owner] += p[static_cast<std::size_t>(j)];
  }
}

}  // namespace

void output_confidences(const std::vector<double>& mass, const CoverageOptions& o, int speed_class, float* out) {
  const std::size_t k = mass.size();
  if (o.confidences == "mass") {
    for (std::size_t s = 0; s < k; ++s) out[s] = static_cast<float>(std::max(mass[s], 1e-6));
    return;
  }
  if (o.confidences != "calibrated" || k == 1) {
    for (std::size_t s = 0; s < k; ++s) out[s] = static_cast<float>(rank_confidence(o, s, k));
    return;
  }
  // The first output's confidence from its mass; the others share the rest as the ranks do, and
  // the first is kept at least as high as the second so that the coverage order stays the
  // confidence order.
  const std::size_t bins = static_cast<std::size_t>(kConfidenceBins);
  const std::size_t bin = std::min(bins - 1, static_cast<std::size_t>(std::max(0.0, mass[0]) * static_cast<double>(bins))) +
                          bins * static_cast<std::size_t>(std::clamp(speed_class, 0, kConfidenceClasses - 1));
  double rest = 0.0;
  for (std::size_t s = 1; s < k; ++s) rest += rank_confidence(o, s, k);
  const double second = rank_confidence(o, 1, k);
  const double first = std::clamp(o.top_confidences[bin], second / (rest + second), 1.0 - 1e-6);
  out[0] = static_cast<float>(first);
  for (std::size_t s = 1; s < k; ++s) out[s] = static_cast<float>((1.0 - first) * rank_confidence(o, s, k) / rest);
}

std::vector<char> moving_at_t(const Batch& b, const ModelConfig& c) {
  const std::int64_t B = b.size(), T = b.history.size(1);
  const Tensor now = b.history.select(1, T - 1).contiguous();  // (B, 7): x, y, vx, vy, ...
  const float* s = now.data_ptr<float>();
  const std::int64_t n = now.size(1);
  std::vector<char> out(static_cast<std::size_t>(B));
  for (std::int64_t i = 0; i < B; ++i) out[static_cast<std::size_t>(i)] = std::hypot(s[i * n + 2], s[i * n + 3]) >= c.stationary_speed;
  return out;
}

std::vector<double> coverage_caps(const std::vector<char>& moving, const ModelConfig& c) {
  std::vector<double> caps(moving.size(), c.merge_radius);
  if (c.coverage_cap_moving < 0.0) return caps;
  for (std::size_t i = 0; i < caps.size(); ++i)
    if (moving[i]) caps[i] = c.coverage_cap_moving;
  return caps;
}

void weighted_median_trajectory(const float* t, const std::vector<double>& w, std::int64_t n, std::int64_t H, float* out) {
  double total = 0.0;
  for (std::int64_t m = 0; m < n; ++m) total += w[static_cast<std::size_t>(m)];
  if (!(total > 0.0)) total = 1.0;
  double last_mean_x = 0.0, last_mean_y = 0.0, x = 0.0, y = 0.0;
  for (std::int64_t h = 0; h < H; ++h) {
    const auto px = [&](std::int64_t m) { return static_cast<double>(t[(m * H + h) * 2]); };
    const auto py = [&](std::int64_t m) { return static_cast<double>(t[(m * H + h) * 2 + 1]); };
    double mean_x = 0.0, mean_y = 0.0;
    for (std::int64_t m = 0; m < n; ++m)
      mean_x += w[static_cast<std::size_t>(m)] * px(m), mean_y += w[static_cast<std::size_t>(m)] * py(m);
    mean_x /= total, mean_y /= total;
    // From the last step's median moved as the mean moved (the first step: the mean), Weiszfeld:
    // each step a mean weighted by w / distance, until it moves less than a centimetre.
    if (h == 0) x = mean_x, y = mean_y;
    else x += mean_x - last_mean_x, y += mean_y - last_mean_y;
    last_mean_x = mean_x, last_mean_y = mean_y;
    for (int it = 0; it < 32; ++it) {
      double sx = 0.0, sy = 0.0, sw = 0.0;
      for (std::int64_t m = 0; m < n; ++m) {
        const double dx = px(m) - x, dy = py(m) - y;
        // 1 mm floor: a hypothesis at the estimate pulls hard, but finitely.
        const double v = w[static_cast<std::size_t>(m)] / std::max(std::sqrt(dx * dx + dy * dy), 1e-3);
        sx += v * px(m), sy += v * py(m), sw += v;
      }
      if (!(sw > 0.0)) break;
      const double dx = sx / sw - x, dy = sy / sw - y;
      x += dx, y += dy;
      if (dx * dx + dy * dy < 1e-4) break;
    }
    out[h * 2] = static_cast<float>(x), out[h * 2 + 1] = static_cast<float>(y);
  }
}

CoverageOptions coverage_options(const Batch& b, const ModelConfig& c) {
  CoverageOptions o;
  const std::vector<char> moving = moving_at_t(b, c);  // for the caps and the median
  o.caps = coverage_caps(moving, c);
  o.temperature = c.coverage_temperature;
  o.rank_confidences = c.rank_confidences;
  o.confidences = c.confidences;
  o.top_confidences = c.top_confidences;
  if (c.first_output == "median") o.median = moving;
  if (c.stay_probabilities.empty() && c.confidences != "calibrated") return o;
  // The history speeds, once, for the stay weights and the confidences' speed classes.
  const Tensor history = b.history.contiguous();
  const std::vector<double> speeds = history_speeds(history.data_ptr<float>(), static_cast<std::size_t>(b.size()),
                                                    static_cast<int>(history.size(1)), c.dt);
  if (!c.stay_probabilities.empty()) o.stay = stay_weights(speeds, b.off_road.empty() ? nullptr : b.off_road.data(), c);
  if (c.confidences == "calibrated")
    for (double s : speeds) o.speed_class.push_back(speed_class(s));
  return o;
}

NetOutput select_modes_by_coverage(const NetOutput& all, std::int64_t k, const CoverageOptions& o) {
  const Tensor traj = all.traj.contiguous();
  const Tensor logits = o.temperature == 1.0 ? all.logits : all.logits / o.temperature;
  const Tensor prob = torch::softmax(logits, 1).to(torch::kDouble).contiguous();
  const std::int64_t B = traj.size(0), M = traj.size(1), H = traj.size(2);
  if (k > M) throw PredictorError("select_modes_by_coverage: more outputs than hypotheses");
  if (o.caps.size() != static_cast<std::size_t>(B)) throw PredictorError("select_modes_by_coverage: one cap per agent");
  if (!o.stay.empty() && o.stay.size() != static_cast<std::size_t>(B))
    throw PredictorError("select_modes_by_coverage: one stay weight per agent");
  if (!o.median.empty() && o.median.size() != static_cast<std::size_t>(B))
    throw PredictorError("select_modes_by_coverage: one median flag per agent");
  Tensor out = torch::empty({B, k, H, 2});
  Tensor conf = torch::empty({B, k});
  const float* t = traj.data_ptr<float>();
  const double* p = prob.data_ptr<double>();
  float* o_xy = out.data_ptr<float>();
  float* o_conf = conf.data_ptr<float>();
  std::vector<float> pool;
  std::vector<double> d, w, mass;
  std::vector<std::int64_t> chosen;
  for (std::int64_t b = 0; b < B; ++b) {
    const double stay = o.stay.empty() ? 0.0 : o.stay[static_cast<std::size_t>(b)];
    const std::int64_t n = M + (stay > 0.0 ? 1 : 0);
    pool.assign(t + b * M * H * 2, t + (b + 1) * M * H * 2);
    pool.resize(static_cast<std::size_t>(n * H * 2), 0.0f);  // the stay hypothesis: the origin throughout
    w.assign(p + b * M, p + (b + 1) * M);
    for (double& v : w) v *= 1.0 - stay;
    if (n > M) w.push_back(stay);
    // The median: one more candidate, of no weight of its own, chosen first; coverage then
    // picks the other outputs around it.
    const bool median = !o.median.empty() && o.median[static_cast<std::size_t>(b)];
    if (median) {
      pool.resize(static_cast<std::size_t>((n + 1) * H * 2));
      weighted_median_trajectory(pool.data(), w, n, H, pool.data() + n * H * 2);
      w.push_back(0.0);
    }
    choose(pool.data(), w, median ? n + 1 : n, H, k, o.caps[static_cast<std::size_t>(b)], median ? n : -1, d, chosen, mass);
    for (std::int64_t s = 0; s < k; ++s)
      std::copy_n(pool.data() + chosen[static_cast<std::size_t>(s)] * H * 2, H * 2, o_xy + (b * k + s) * H * 2);
    output_confidences(mass, o, o.speed_class.empty() ? 0 : o.speed_class[static_cast<std::size_t>(b)], o_conf + b * k);
  }
  return NetOutput{out, torch::log(conf)};
}

NetOutput select_modes_by_coverage(const NetOutput& all, std::int64_t k, const std::vector<double>& caps,
                                   const std::vector<double>& rank_confidences) {
  CoverageOptions o;
  o.caps = caps;
  o.rank_confidences = rank_confidences;
  return select_modes_by_coverage(all, k, o);
}

NetOutput select_modes_by_coverage(const NetOutput& all, std::int64_t k, double cap,
                                   const std::vector<double>& rank_confidences) {
  return select_modes_by_coverage(all, k, std::vector<double>(static_cast<std::size_t>(all.traj.size(0)), cap),
                                  rank_confidences);
}

}  // namespace catf::predictor::internal
