// Confidences recalibrated online from the predictor's own resolved predictions
// (docs/experiments/online_confidence.md). catf eval does it through each recording
// (ModelConfig::confidence_adapt); OnlineConfidence does it for a loop that predicts as its
// tracks grow, as a vehicle does (Python's PredictorSession): each call first learns from the
// remembered forecasts whose horizon has passed, then shifts the new forecasts' top confidence,
// then remembers them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "catf/dataset/tracks.h"
#include "catf/predictor/features.h"
#include "catf/predictor/predictor.h"

namespace catf::predictor {

namespace internal {
struct Top;  // an agent's most confident hypothesis (predictor/src/online_confidence.h)
}

// One class's resolved outcomes (stopped or moving agents): each the logit of a forecast's top
// confidence as the model gave it and whether that hypothesis was the closest. The shift is the
// MAP logit offset under a Gaussian prior of strength `prior`; only the latest kWindow outcomes
// count, so memory stays bounded and the shift follows the traffic.
class OutcomeShift {
 public:
  static constexpr std::size_t kWindow = 5000;
  explicit OutcomeShift(double prior) : prior_(prior) {}
  void add(double logit, bool hit);
  double shift();  // 0 without outcomes; solved again only after an add
  std::size_t size() const { return z_.size(); }

 private:
  double prior_;
  std::vector<double> z_, hit_;
  std::size_t next_ = 0;  // where the next outcome goes once the window is full
  double b_ = 0.0;        // the last shift, where Newton's method starts
  bool solved_ = true;    // b_ is the shift of the outcomes as they are
};

class OnlineConfidence {
 public:
  // prior: ModelConfig::confidence_adapt (> 0). future: the forecasts' horizon in frames.
  // max_pending: how many forecasts may wait for their outcome; when full, those of the scenes
  // absent from the current call are forgotten first.
  OnlineConfidence(double prior, int future, std::size_t max_pending = 20000);

  // `forecasts` are the predictions from `features` (in order) on `recordings`' frames. Resolves
  // the remembered forecasts whose horizon has passed by their scene's latest frame in
  // `features` against their agent's observed positions in `recordings` (the scene's; one seen at
  // fewer than half the steps is dropped), shifts the top confidence of `forecasts`, then
  // remembers them (an agent's at most once a second, as catf eval samples).
  void update(const Features& features, const std::vector<dataset::Recording>& recordings,
              std::vector<AgentForecast>& forecasts);

  std::size_t outcomes() const { return seen_[0].size() + seen_[1].size(); }
  std::size_t pending() const { return pending_count_; }

 private:
  struct Pending {
    std::int64_t frame = 0;  // the file's frame of t
    bool moving = false;
    double logit = 0.0;      // the model's top confidence
    std::size_t top = 0, steps = 0;
    std::vector<float> xy;   // K x steps x 2, map frame
  };
  void resolve(const std::map<std::string, std::int64_t>& now, const std::vector<dataset::Recording>& recordings);
  void forget_absent(const std::map<std::string, std::int64_t>& now);
  void remember(const Features& features, const std::vector<AgentForecast>& forecasts, const std::vector<char>& moving,
                const std::vector<internal::Top>& tops);

  double prior_;
  int future_;
  std::size_t max_pending_;
  OutcomeShift seen_[2] = {OutcomeShift(prior_), OutcomeShift(prior_)};  // stopped, moving
  std::map<std::pair<std::string, std::string>, std::vector<Pending>> pending_;  // by (scene, agent), oldest first
  std::size_t pending_count_ = 0;
};

}  // namespace catf::predictor
