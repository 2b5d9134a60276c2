#include "online_confidence.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "catf/predictor/agent_metrics.h"
#include "catf/predictor/error.h"
#include "stationary.h"

namespace catf::predictor::internal {
namespace {

constexpr double kClip = 1e-4;  // confidences this close to 0 or 1 count as that far off

double logit(double c) {
  c = std::clamp(c, kClip, 1.0 - kClip);
  return std::log(c / (1.0 - c));
}
double sigmoid(double z) { return 1.0 / (1.0 + std::exp(-z)); }

// Resolved outcomes of one class: logits and whether the first output was the closest.
struct Outcomes {
  std::vector<double> z, hit;
  double b = 0.0;  // the last shift, where Newton's method starts next
};

// The shift b maximising sum log-likelihood(hit | sigmoid(z + b)) - prior b^2 / 2: concave, so
// Newton's method from the last shift converges in a few steps.
double shift(Outcomes& o, double prior) {
  for (int it = 0; it < 20; ++it) {
    double g = -prior * o.b, h = prior;
    for (std::size_t j = 0; j < o.z.size(); ++j) {
      const double q = sigmoid(o.z[j] + o.b);
      g += o.hit[j] - q, h += q * (1.0 - q);
    }
    const double step = g / h;
    o.b += step;
    if (std::abs(step) < 1e-6) break;
  }
  return o.b;
}

// The most confident hypothesis (the first of equals) and its share of the confidences.
std::size_t top_of(const feasibility::AgentPrediction& a, double& share) {
  std::size_t top = 0;
  double total = 0.0;
  for (std::size_t k = 0; k < a.confidences.size(); ++k) {
    total += a.confidences[k];
    if (a.confidences[k] > a.confidences[top]) top = k;
  }
  share = total > 0.0 ? a.confidences[top] / total : 0.0;
  return top;
}

// The most confident hypothesis's share set to c, the others scaled to keep the sum; never below
// the largest of the others after the scaling, so that the ranking stays.
void set_top(feasibility::AgentPrediction& a, std::size_t top, double c) {
  double others = 0.0, next = 0.0;
  for (std::size_t k = 0; k < a.confidences.size(); ++k)
    if (k != top) others += a.confidences[k], next = std::max(next, a.confidences[k]);
  const double total = a.confidences[top] + others;
  if (!(others > 0.0)) return;
  c = std::clamp(c * total, next * total / (others + next), total);
  const double scale = (total - c) / others;
  double largest = 0.0;  // of the others after scaling: rounding must not lift one above the top
  for (std::size_t k = 0; k < a.confidences.size(); ++k)
    if (k != top) largest = std::max(largest, a.confidences[k] *= scale);
  a.confidences[top] = std::max(c, largest);  // a tie keeps it first: the others equal to it come after
}

}  // namespace

void adapt_confidences(const Features& f, feasibility::Predictions& p, double prior) {
  if (!(prior > 0.0) || f.spec.future <= 0) return;
  if (p.agents.size() != f.count) throw PredictorError("adapt_confidences: one prediction per sample is needed");
  const std::vector<std::int8_t> hit = top_is_closest(f, p);
  // The recordings' samples in time order.
  std::map<std::pair<std::uint16_t, std::string>, std::vector<std::size_t>> recordings;
  for (std::size_t i = 0; i < f.count; ++i) {
    const std::uint16_t m = i < f.map_id.size() ? f.map_id[i] : 0;
    recordings[{m, f.scene_id[i]}].push_back(i);
  }
  const std::int64_t H = f.spec.future;
  for (auto& [key, rows] : recordings) {
    std::stable_sort(rows.begin(), rows.end(), [&](std::size_t a, std::size_t b) { return f.frame_id[a] < f.frame_id[b]; });
    std::vector<int> moving(rows.size());
    std::vector<std::size_t> top(rows.size());
    std::vector<double> z(rows.size());
    for (std::size_t r = 0; r < rows.size(); ++r) {
      const std::size_t i = rows[r];
      moving[r] = speed_class(history_speed(f.history_of(i), f.spec.tokens(), f.spec.dt)) > 0;
      double share = 0.0;
      top[r] = top_of(p.agents[i], share);
      z[r] = logit(share);
    }
    Outcomes seen[2];
    std::size_t resolved = 0;  // rows[0, resolved) have been added to `seen`
    for (std::size_t r = 0; r < rows.size();) {
      const std::int64_t t = f.frame_id[rows[r]];
      for (; resolved < rows.size() && f.frame_id[rows[resolved]] + H <= t; ++resolved)
        if (hit[rows[resolved]] >= 0) {
          Outcomes& o = seen[moving[resolved]];
          o.z.push_back(z[resolved]), o.hit.push_back(hit[rows[resolved]]);
        }
      double b[2] = {0.0, 0.0};
      for (int c = 0; c < 2; ++c)
        if (!seen[c].z.empty()) b[c] = shift(seen[c], prior);
      for (; r < rows.size() && f.frame_id[rows[r]] == t; ++r) {
        feasibility::AgentPrediction& a = p.agents[rows[r]];
        if (a.confidences.size() > 1 && !seen[moving[r]].z.empty()) set_top(a, top[r], sigmoid(z[r] + b[moving[r]]));
      }
    }
  }
}

}  // namespace catf::predictor::internal
