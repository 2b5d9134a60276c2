#include "catf/predictor/online_confidence.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "catf/predictor/agent_metrics.h"
#include "catf/predictor/error.h"
#include "online_confidence.h"
#include "stationary.h"

namespace catf::predictor {
namespace {

constexpr double kClip = 1e-4;  // confidences this close to 0 or 1 count as that far off

double logit(double c) {
  c = std::clamp(c, kClip, 1.0 - kClip);
  return std::log(c / (1.0 - c));
}
double sigmoid(double z) { return 1.0 / (1.0 + std::exp(-z)); }

using internal::Top;

Top top_of(const std::vector<double>& conf) {
  Top top;
  double total = 0.0;
  for (std::size_t k = 0; k < conf.size(); ++k) {
    total += conf[k];
    if (conf[k] > conf[top.index]) top.index = k;
  }
  top.logit = logit(total > 0.0 ? conf[top.index] / total : 0.0);
  return top;
}

// The most confident hypothesis's share set to c, the others scaled to keep the sum; never below
// the largest of the others after the scaling, so that the ranking stays.
void set_top(std::vector<double>& conf, std::size_t top, double c) {
  double others = 0.0, next = 0.0;
  for (std::size_t k = 0; k < conf.size(); ++k)
    if (k != top) others += conf[k], next = std::max(next, conf[k]);
  const double total = conf[top] + others;
  if (!(others > 0.0)) return;
  c = std::clamp(c * total, next * total / (others + next), total);
  const double scale = (total - c) / others;
  double largest = 0.0;  // of the others after scaling: rounding must not lift one above the top
  for (std::size_t k = 0; k < conf.size(); ++k)
    if (k != top) largest = std::max(largest, conf[k] *= scale);
  conf[top] = std::max(c, largest);  // a tie keeps it first: the others equal to it come after
}

// Stopped or moving, as the confidences' speed classes split them (kConfidenceSpeedEnds[0]).
bool moving_of(const Features& f, std::size_t i) {
  return internal::speed_class(internal::history_speed(f.history_of(i), f.spec.tokens(), f.spec.dt)) > 0;
}

// Shifts one agent's top confidence by its class's shift, when that class has outcomes.
void shift_top(std::vector<double>& conf, const Top& top, OutcomeShift& seen) {
  if (conf.size() < 2 || seen.size() == 0) return;
  set_top(conf, top.index, sigmoid(top.logit + seen.shift()));
}

}  // namespace

void OutcomeShift::add(double z, bool hit) {
  solved_ = false;
  if (z_.size() < kWindow) {
    z_.push_back(z), hit_.push_back(hit ? 1.0 : 0.0);
    return;
  }
  z_[next_] = z, hit_[next_] = hit ? 1.0 : 0.0;
  next_ = (next_ + 1) % kWindow;
}

// The b maximising sum log-likelihood(hit | sigmoid(z + b)) - prior b^2 / 2: concave, so Newton's
// method from the last shift converges in a few steps.
double OutcomeShift::shift() {
  if (z_.empty() || solved_) return z_.empty() ? 0.0 : b_;
  solved_ = true;
  for (int it = 0; it < 20; ++it) {
    double g = -prior_ * b_, h = prior_;
    for (std::size_t j = 0; j < z_.size(); ++j) {
      const double q = sigmoid(z_[j] + b_);
      g += hit_[j] - q, h += q * (1.0 - q);
    }
    const double step = g / h;
    b_ += step;
    if (std::abs(step) < 1e-6) break;
  }
  return b_;
}

namespace internal {

void adapt_confidences(const Features& f, feasibility::Predictions& p, double prior) {
  if (!(prior > 0.0) || f.spec.future <= 0) return;
  if (p.agents.size() != f.count) throw PredictorError("adapt_confidences: one prediction per sample is needed");
  const std::vector<std::int8_t> hit = top_is_closest(f, p);
  std::map<std::pair<std::uint16_t, std::string>, std::vector<std::size_t>> recordings;  // their samples
  for (std::size_t i = 0; i < f.count; ++i) recordings[{i < f.map_id.size() ? f.map_id[i] : 0, f.scene_id[i]}].push_back(i);
  for (auto& [key, rows] : recordings) {
    std::stable_sort(rows.begin(), rows.end(), [&](std::size_t a, std::size_t b) { return f.frame_id[a] < f.frame_id[b]; });
    std::vector<char> moving(rows.size());
    std::vector<Top> top(rows.size());  // as the model gave them, before any shift
    for (std::size_t r = 0; r < rows.size(); ++r)
      moving[r] = moving_of(f, rows[r]), top[r] = top_of(p.agents[rows[r]].confidences);
    OutcomeShift seen[2] = {OutcomeShift(prior), OutcomeShift(prior)};
    std::size_t resolved = 0;  // rows[0, resolved) have been added to `seen`
    for (std::size_t r = 0; r < rows.size(); ++r) {
      for (; resolved < rows.size() && f.frame_id[rows[resolved]] + f.spec.future <= f.frame_id[rows[r]]; ++resolved)
        if (hit[rows[resolved]] >= 0) seen[moving[resolved] ? 1 : 0].add(top[resolved].logit, hit[rows[resolved]] == 1);
      shift_top(p.agents[rows[r]].confidences, top[r], seen[moving[r] ? 1 : 0]);
    }
  }
}

}  // namespace internal

OnlineConfidence::OnlineConfidence(double prior, int future, std::size_t max_pending)
    : prior_(prior), future_(future), max_pending_(max_pending) {
  if (!(prior > 0.0)) throw PredictorError("OnlineConfidence: the prior must be > 0");
  if (future < 1) throw PredictorError("OnlineConfidence: the horizon must be at least one frame");
}

void OnlineConfidence::update(const Features& f, const std::vector<dataset::Recording>& recordings,
                              std::vector<AgentForecast>& forecasts) {
  if (forecasts.size() != f.count) throw PredictorError("OnlineConfidence: one forecast per sample is needed");
  std::map<std::string, std::int64_t> now;  // each scene's latest frame in this call
  for (std::size_t i = 0; i < f.count; ++i) {
    const auto [it, added] = now.emplace(f.scene_id[i], f.frame_id[i]);
    if (!added) it->second = std::max(it->second, f.frame_id[i]);
  }
  resolve(now, recordings);
  if (pending_count_ + f.count > max_pending_) forget_absent(now);
  std::vector<char> moving(f.count);
  std::vector<Top> top(f.count);
  for (std::size_t i = 0; i < f.count; ++i) moving[i] = moving_of(f, i), top[i] = top_of(forecasts[i].confidences);
  remember(f, forecasts, moving, top);
  for (std::size_t i = 0; i < f.count; ++i) shift_top(forecasts[i].confidences, top[i], seen_[moving[i] ? 1 : 0]);
}

namespace {

// 1 when the top hypothesis had the lowest mean displacement over the agent's observed frames
// after t, 0 when another had, -1 when it was seen at fewer than half of them.
int outcome(const float* xy, std::size_t hypotheses, std::size_t steps, std::size_t top, std::int64_t local,
            std::size_t horizon, const dataset::Track& track) {
  std::vector<double> sum(hypotheses, 0.0);
  std::size_t seen = 0;
  for (std::size_t s = 0; s < horizon; ++s) {
    const dataset::AgentState* st = track.at(local + static_cast<std::int64_t>(s) + 1);
    if (!st) continue;
    ++seen;
    for (std::size_t k = 0; k < hypotheses; ++k) {
      const float* w = xy + (k * steps + s) * 2;
      sum[k] += std::hypot(w[0] - st->x, w[1] - st->y);
    }
  }
  if (2 * seen < horizon) return -1;
  for (std::size_t k = 0; k < hypotheses; ++k)
    if (sum[k] < sum[top]) return 0;
  return 1;
}

}  // namespace

void OnlineConfidence::resolve(const std::map<std::string, std::int64_t>& now,
                               const std::vector<dataset::Recording>& recordings) {
  std::map<std::string, const dataset::Recording*> by_scene;
  for (const dataset::Recording& r : recordings) by_scene.emplace(r.scene_id, &r);
  for (auto it = pending_.begin(); it != pending_.end();) {
    const auto t = now.find(it->first.first);
    if (t != now.end()) {
      const auto rec = by_scene.find(it->first.first);
      const long track = rec == by_scene.end() ? -1 : rec->second->find_track(it->first.second);
      std::vector<Pending> keep;
      for (Pending& p : it->second) {
        if (p.frame <= t->second && p.frame + future_ > t->second) {
          keep.push_back(std::move(p));
          continue;
        }
        --pending_count_;
        if (p.frame > t->second || track < 0) continue;  // time went back (another log), or the agent is gone
        const std::size_t horizon = std::min<std::size_t>(p.steps, static_cast<std::size_t>(future_));
        const int hit = outcome(p.xy.data(), p.xy.size() / (2 * p.steps), p.steps, p.top,
                                p.frame - rec->second->first_frame_id, horizon,
                                rec->second->tracks[static_cast<std::size_t>(track)]);
        if (hit >= 0) seen_[p.moving].add(p.logit, hit == 1);
      }
      it->second = std::move(keep);
    }
    it = it->second.empty() ? pending_.erase(it) : std::next(it);
  }
}

// Scenes no call names any more would hold their forecasts for ever.
void OnlineConfidence::forget_absent(const std::map<std::string, std::int64_t>& now) {
  for (auto it = pending_.begin(); it != pending_.end();) {
    if (now.count(it->first.first)) {
      ++it;
      continue;
    }
    pending_count_ -= it->second.size();
    it = pending_.erase(it);
  }
}

void OnlineConfidence::remember(const Features& f, const std::vector<AgentForecast>& forecasts,
                                const std::vector<char>& moving, const std::vector<Top>& tops) {
  const std::int64_t every = std::max<std::int64_t>(1, std::llround(1.0 / f.spec.dt));  // once a second
  for (std::size_t i = 0; i < f.count; ++i) {
    const AgentForecast& a = forecasts[i];
    if (a.hypotheses() < 2 || a.steps == 0 || pending_count_ >= max_pending_) continue;
    std::vector<Pending>& list = pending_[{a.scene_id, a.agent_id}];
    if (!list.empty() && list.back().frame <= a.frame_id && a.frame_id < list.back().frame + every) continue;
    Pending p;
    p.frame = a.frame_id, p.moving = moving[i] != 0, p.logit = tops[i].logit, p.top = tops[i].index, p.steps = a.steps;
    p.xy.reserve(a.xy.size() * 2);
    for (const map::Point& w : a.xy) p.xy.push_back(static_cast<float>(w.x)), p.xy.push_back(static_cast<float>(w.y));
    list.push_back(std::move(p));
    ++pending_count_;
  }
}

}  // namespace catf::predictor
