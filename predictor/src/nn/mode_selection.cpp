#include "nn/mode_selection.h"

#include <algorithm>
#include <numeric>
#include <vector>

namespace catf::predictor::internal {

using torch::Tensor;

NetOutput select_modes(const NetOutput& all, std::int64_t k, double radius) {
  const Tensor traj = all.traj.contiguous(), prob = torch::softmax(all.logits, 1).contiguous();
  const std::int64_t B = traj.size(0), M = traj.size(1), H = traj.size(2);
  Tensor out = torch::empty({B, k, H, 2});
  Tensor conf = torch::empty({B, k});
  const float* t = traj.data_ptr<float>();
  const float* p = prob.data_ptr<float>();
  float* o = out.data_ptr<float>();
  float* c = conf.data_ptr<float>();
  const double r2 = radius * radius;
  std::vector<std::int64_t> order(static_cast<std::size_t>(M)), owner(static_cast<std::size_t>(M));
  std::vector<std::int64_t> chosen;
  std::vector<double> mass;
  for (std::int64_t b = 0; b < B; ++b) {
    const float* tb = t + b * M * H * 2;
    const float* pb = p + b * M;
    const auto end_of = [&](std::int64_t m) { return tb + (m * H + H - 1) * 2; };
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](std::int64_t x, std::int64_t y) { return pb[x] > pb[y]; });
    chosen.clear();
    mass.clear();
    // Greedy: the most confident unclaimed hypothesis is chosen; a later one whose end lies within
    // the radius of a chosen one's end gives it its confidence.
    for (std::int64_t m : order) {
      std::int64_t near = -1;
      double best = r2;
      for (std::size_t s = 0; s < chosen.size(); ++s) {
        const float* a = end_of(chosen[s]);
        const float* e = end_of(m);
        const double d = (a[0] - e[0]) * (a[0] - e[0]) + (a[1] - e[1]) * (a[1] - e[1]);
        if (d <= best) best = d, near = static_cast<std::int64_t>(s);
      }
      if (near < 0 && static_cast<std::int64_t>(chosen.size()) < k) {
        owner[static_cast<std::size_t>(m)] = static_cast<std::int64_t>(chosen.size());
        chosen.push_back(m);
        mass.push_back(pb[m]);
      } else if (near >= 0) {
        owner[static_cast<std::size_t>(m)] = near;
        mass[static_cast<std::size_t>(near)] += pb[m];
      } else {
        owner[static_cast<std::size_t>(m)] = -1;  // beyond the K chosen and near none: dropped
      }
    }
    // Fewer than K apart: the most confident absorbed ones fill the rest, taking their own back.
    for (std::int64_t m : order) {
      if (static_cast<std::int64_t>(chosen.size()) >= k) break;
      if (std::find(chosen.begin(), chosen.end(), m) != chosen.end() || owner[static_cast<std::size_t>(m)] < 0) continue;
      mass[static_cast<std::size_t>(owner[static_cast<std::size_t>(m)])] -= pb[m];
      chosen.push_back(m);
      mass.push_back(pb[m]);
    }
    double total = 0.0;
    for (double v : mass) total += std::max(v, 0.0);
    for (std::int64_t s = 0; s < k; ++s) {
      std::copy_n(tb + chosen[static_cast<std::size_t>(s)] * H * 2, H * 2, o + (b * k + s) * H * 2);
      c[b * k + s] = static_cast<float>(std::max(mass[static_cast<std::size_t>(s)], 0.0) / std::max(total, 1e-12));
    }
  }
  return NetOutput{out, torch::log(conf.clamp_min(1e-12))};
}

}  // namespace catf::predictor::internal
