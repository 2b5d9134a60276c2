// The online recalibration of the most confident hypothesis's confidence (online_confidence.h):
// causal, per recording and class, ranking kept.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "catf/predictor/agent_metrics.h"
#include "catf/predictor/error.h"
#include "catf/predictor/online_confidence.h"
#include "online_confidence.h"

namespace cp = catf::predictor;
namespace ci = catf::predictor::internal;

namespace {

// `n` moving samples of recording "rec", one every `every` frames from frame 0, each with two
// future steps (truth at x = 1, 2) and two hypotheses: the first exact, the second 3 m aside.
// The model says 0.4 for the first: it is the closest every time.
struct Case {
  cp::Features f;
  catf::feasibility::Predictions p;
  Case(std::size_t n, std::int64_t every, const char* recording = "rec") {
    f.spec.history = 1;
    f.spec.future = 2;
    add(n, every, recording);
  }
  void add(std::size_t n, std::int64_t every, const char* recording) {
    for (std::size_t i = 0; i < n; ++i) {
      f.history.insert(f.history.end(), {-1.0f, 0, 10, 0, 0, 1, 1, 0, 0, 10, 0, 0, 1, 1});  // 10 m/s
      f.future.insert(f.future.end(), {1, 0, 2, 0});
      f.future_avail.insert(f.future_avail.end(), {1, 1});
      f.pose.insert(f.pose.end(), {0, 0, 0});
      f.map_id.push_back(0);
      f.scene_id.push_back(recording);
      f.agent_id.push_back(std::to_string(f.count));
      f.frame_id.push_back(static_cast<std::int64_t>(i) * every);
      catf::feasibility::AgentPrediction a;
      a.steps = 2;
      a.offset = p.waypoints.size();
      a.confidences = {0.4, 0.3, 0.3};
      p.waypoints.insert(p.waypoints.end(), {{1, 0}, {2, 0}, {1, 3}, {2, 3}, {1, -3}, {2, -3}});
      p.agents.push_back(a);
      ++f.count;
    }
  }
};

}  // namespace

TEST(OnlineConfidence, TopIsClosestSaysWhetherTheMostConfidentWasTheClosest) {
  Case c(2, 1);
  c.p.agents[1].confidences = {0.2, 0.5, 0.3};  // the second hypothesis is now the most confident
  c.f.future_avail[2] = c.f.future_avail[3] = 0;
  EXPECT_EQ(cp::top_is_closest(c.f, c.p), (std::vector<std::int8_t>{1, -1}));
  c.f.future_avail[3] = 1;
  EXPECT_EQ(cp::top_is_closest(c.f, c.p), (std::vector<std::int8_t>{1, 0}));
}

TEST(OnlineConfidence, OnlyOutcomesWhoseHorizonHasPassedMoveTheConfidence) {
  Case c(40, 1);
  ci::adapt_confidences(c.f, c.p, 10.0);
  // Frames 0 and 1 have no resolved outcome (a future of 2 frames): unchanged.
  EXPECT_DOUBLE_EQ(c.p.agents[0].confidences[0], 0.4);
  EXPECT_DOUBLE_EQ(c.p.agents[1].confidences[0], 0.4);
  // Then the first output was always the closest: its confidence rises, more with more outcomes.
  EXPECT_GT(c.p.agents[2].confidences[0], 0.4);
  for (std::size_t i = 3; i < 40; ++i) EXPECT_GT(c.p.agents[i].confidences[0], c.p.agents[i - 1].confidences[0]);
  EXPECT_NEAR(c.p.agents[39].confidences[0], 0.687, 0.002);  // 37 outcomes against the prior of 10
  for (const auto& a : c.p.agents) {
    EXPECT_NEAR(std::accumulate(a.confidences.begin(), a.confidences.end(), 0.0), 1.0, 1e-9) << "the sum kept";
    EXPECT_DOUBLE_EQ(a.confidences[1], a.confidences[2]) << "the others in their ratio";
  }
  // Causal: changing a sample's own outcome, or a later one's, leaves its confidence alone.
  Case d(40, 1);
  for (std::size_t i = 20; i < 40; ++i) d.f.future[4 * i + 1] = d.f.future[4 * i + 3] = 3.0f;  // the second is exact
  ci::adapt_confidences(d.f, d.p, 10.0);
  for (std::size_t i = 0; i < 22; ++i) EXPECT_DOUBLE_EQ(d.p.agents[i].confidences[0], c.p.agents[i].confidences[0]) << i;
  EXPECT_LT(d.p.agents[39].confidences[0], c.p.agents[39].confidences[0]);
}

TEST(OnlineConfidence, TheRankingStaysAndRecordingsAndClassesStayApart) {
  Case c(30, 1);
  for (std::size_t i = 0; i < 30; ++i) c.f.future[4 * i + 1] = c.f.future[4 * i + 3] = 3.0f;  // never the first
  c.add(30, 1, "other");                                                                    // always the first
  // One stopped sample late in "rec": the moving outcomes must not move it.
  c.add(1, 1, "rec");
  c.f.frame_id.back() = 29;
  std::fill(c.f.history.end() - 14, c.f.history.end(), 0.0f);
  c.f.history.end()[-14 + 5] = c.f.history.end()[-14 + 6] = c.f.history.end()[-7 + 5] = c.f.history.end()[-7 + 6] = 1.0f;
  ci::adapt_confidences(c.f, c.p, 10.0);
  for (std::size_t i = 2; i < 30; ++i) {
    const auto& k = c.p.agents[i].confidences;
    EXPECT_LT(k[0], 0.4);
    EXPECT_GE(k[0], k[1]) << "the first stays the most confident";
    EXPECT_GT(c.p.agents[30 + i].confidences[0], 0.4) << "the other recording learns its own";
  }
  EXPECT_DOUBLE_EQ(c.p.agents[60].confidences[0], 0.4) << "no stopped outcome yet";
  // Off: unchanged.
  Case d(10, 1);
  ci::adapt_confidences(d.f, d.p, 0.0);
  for (const auto& a : d.p.agents) EXPECT_DOUBLE_EQ(a.confidences[0], 0.4);
}

namespace {

// One agent at frame t of a recording where track "0" drives along x at 1 m a frame: its
// features (1 s a frame, two future steps) and its forecast, the first hypothesis exact.
struct Step {
  cp::Features f;
  std::vector<cp::AgentForecast> forecasts;
  Step(std::int64_t t, const char* agent = "0") {
    f.spec.history = 1, f.spec.future = 2, f.spec.dt = 1.0;
    f.count = 1;
    f.history = {-1.0f, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 1, 1};  // 1 m/s: moving
    f.pose = {static_cast<double>(t), 0, 0};
    f.scene_id = {"rec"}, f.agent_id = {agent}, f.frame_id = {t};
    cp::AgentForecast a;
    a.scene_id = "rec", a.agent_id = agent, a.frame_id = t, a.steps = 2;
    a.confidences = {0.4, 0.3, 0.3};
    const double x = static_cast<double>(t);
    a.xy = {{x + 1, 0}, {x + 2, 0}, {x + 1, 3}, {x + 2, 3}, {x + 1, -3}, {x + 2, -3}};
    forecasts.push_back(a);
  }
};

std::vector<catf::dataset::Recording> driving(std::int64_t frames) {
  catf::dataset::Recording r;
  r.scene_id = "rec", r.frame_count = frames;
  catf::dataset::Track t;
  t.id = "0";
  for (std::int64_t k = 0; k < frames; ++k) {
    catf::dataset::AgentState s;
    s.x = static_cast<double>(k);
    t.states.push_back(s), t.present.push_back(1);
  }
  r.tracks.push_back(t);
  r.index_frames();
  return {r};
}

}  // namespace

TEST(OnlineConfidence, ALoopLearnsFromItsForecastsOnceTheirHorizonHasPassed) {
  const std::vector<catf::dataset::Recording> recording = driving(20);
  cp::OnlineConfidence online(10.0, 2);
  Step t0(0), t1(1), t2(2);
  online.update(t0.f, recording, t0.forecasts);
  online.update(t1.f, recording, t1.forecasts);
  EXPECT_EQ(online.outcomes(), 0u);
  EXPECT_EQ(online.pending(), 2u);
  EXPECT_DOUBLE_EQ(t1.forecasts[0].confidences[0], 0.4) << "nothing resolved yet";
  online.update(t2.f, recording, t2.forecasts);  // frame 0's horizon has passed: its first was right
  EXPECT_EQ(online.outcomes(), 1u);
  EXPECT_GT(t2.forecasts[0].confidences[0], 0.4);
  EXPECT_NEAR(t2.forecasts[0].confidences[0] + 2 * t2.forecasts[0].confidences[1], 1.0, 1e-12);
  // An agent the recording does not have is forgotten without an outcome; time going back (a
  // new log under the same name) forgets what lies ahead of it.
  Step ghost(3, "9");
  online.update(ghost.f, recording, ghost.forecasts);  // frame 1's resolves
  EXPECT_EQ(online.outcomes(), 2u);
  EXPECT_EQ(online.pending(), 2u);  // frame 2's (agent 0) and frame 3's (agent 9)
  Step late(6, "9"), later(7);
  online.update(late.f, recording, late.forecasts);
  EXPECT_EQ(online.outcomes(), 3u) << "frame 2's resolved, agent 9's forgotten";
  online.update(later.f, recording, later.forecasts);
  EXPECT_EQ(online.pending(), 2u);  // frames 6 (agent 9) and 7 (agent 0)
  Step back(0);
  online.update(back.f, recording, back.forecasts);
  EXPECT_EQ(online.pending(), 1u) << "only the forecast just made";
  EXPECT_EQ(online.outcomes(), 3u);
  EXPECT_THROW(cp::OnlineConfidence(0.0, 2), cp::PredictorError);
}

TEST(OnlineConfidence, WhenFullTheScenesNoLongerCalledAreForgotten) {
  const std::vector<catf::dataset::Recording> recording = driving(20);
  cp::OnlineConfidence online(10.0, 2, 2);
  Step a(0, "0"), b(0, "1"), c(1, "2");
  online.update(a.f, recording, a.forecasts);
  online.update(b.f, recording, b.forecasts);
  EXPECT_EQ(online.pending(), 2u);
  c.f.scene_id = {"elsewhere"}, c.forecasts[0].scene_id = "elsewhere";
  online.update(c.f, recording, c.forecasts);
  EXPECT_EQ(online.pending(), 1u) << "rec's two forgotten, the new one remembered";
}
