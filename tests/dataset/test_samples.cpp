// The agent-centric frame, samples (history, future, masks, stride) and the splits.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include "catf/dataset/samples.h"
#include "catf/dataset/split.h"
#include "catf/dataset/readers.h"
#include "catf/dataset/transform.h"
#include "test_support.h"

using namespace catf::dataset;

namespace {

// One agent driving at `speed` along `heading` from (x0, y0), present in frames [first, first+n).
Recording straight_line(double x0, double y0, double heading, double speed, std::int64_t first, std::size_t n,
                        std::int64_t frames) {
  Recording r;
  r.scene_id = "line";
  r.frame_count = frames;
  r.intern_type("car");
  Track t;
  t.id = "a";
  t.first_frame = first;
  for (std::size_t k = 0; k < n; ++k) {
    AgentState s;
    s.x = x0 + speed * 0.1 * static_cast<double>(k) * std::cos(heading);
    s.y = y0 + speed * 0.1 * static_cast<double>(k) * std::sin(heading);
    s.heading = heading;
    s.vx = speed * std::cos(heading), s.vy = speed * std::sin(heading);
    s.length = 4.5, s.width = 1.8;
    t.states.push_back(s);
  }
  t.present.assign(n, 1);
  r.tracks.push_back(t);
  r.index_frames();
  return r;
}

}  // namespace

TEST(Transform, RoundTripAndAxes) {
  std::mt19937_64 gen(7);
  std::uniform_real_distribution<double> u(-1000, 1000), a(-10, 10);
  for (int i = 0; i < 1000; ++i) {
    AgentState s;
    s.x = u(gen), s.y = u(gen), s.heading = a(gen);
    const Eigen::Vector2d p(u(gen), u(gen));
    const Eigen::Vector2d back = agent_to_map(s) * (map_to_agent(s) * p);
    EXPECT_NEAR((back - p).norm(), 0.0, 1e-9);
  }
  // Heading north: a point 5 m north is 5 m ahead (+x), one 3 m west is 3 m to the left (+y).
  AgentState s;
  s.x = 10, s.y = 20, s.heading = M_PI / 2;
  const Eigen::Vector2d ahead = map_to_agent(s) * Eigen::Vector2d(10, 25);
  const Eigen::Vector2d left = map_to_agent(s) * Eigen::Vector2d(7, 20);
  EXPECT_NEAR(ahead.x(), 5, 1e-12);
  EXPECT_NEAR(ahead.y(), 0, 1e-12);
  EXPECT_NEAR(left.x(), 0, 1e-12);
  EXPECT_NEAR(left.y(), 3, 1e-12);
  double pts[4] = {10, 25, 7, 20};
  transform_points(map_to_agent(s), pts, 2, pts);
  EXPECT_NEAR(pts[0], 5, 1e-12);
  EXPECT_NEAR(pts[3], 3, 1e-12);
  EXPECT_NEAR(wrap_angle(3 * M_PI), M_PI, 1e-12);
  EXPECT_NEAR(wrap_angle(-M_PI), M_PI, 1e-12);
}

TEST(Samples, HistoryFutureInTheAgentFrame) {
  const double heading = 0.7;
  const Recording r = straight_line(100, -50, heading, 10.0, 0, 200, 200);
  const std::vector<Recording> recs = {r};
  const std::vector<SampleRef> refs = enumerate_samples(recs);
  // Frames 10, 20, ..., 140 (t - 10 >= 0 and t + 50 <= 199).
  ASSERT_EQ(refs.size(), 14u);
  EXPECT_EQ(refs.front().frame, 10);
  EXPECT_EQ(refs.back().frame, 140);
  const Sample s = make_sample(recs, refs[2]);
  ASSERT_EQ(s.history.size(), 11u);
  ASSERT_EQ(s.future.size(), 50u);
  for (std::size_t k = 0; k < 11; ++k) {  // 1 m per frame, behind the agent on its x axis
    EXPECT_NEAR(s.history[k].x(), -(10.0 - static_cast<double>(k)), 1e-9);
    EXPECT_NEAR(s.history[k].y(), 0.0, 1e-9);
    EXPECT_NEAR(s.history_velocity[k].x(), 10.0, 1e-9);
    EXPECT_NEAR(s.history_heading[k], 0.0, 1e-12);
    EXPECT_EQ(s.history_avail[k], 1);
  }
  for (std::size_t k = 0; k < 50; ++k) {
    EXPECT_NEAR(s.future[k].x(), static_cast<double>(k + 1), 1e-9);
    EXPECT_NEAR(s.future[k].y(), 0.0, 1e-9);
  }
  // And back to the map frame.
  const Eigen::Vector2d end = s.agent_to_map * s.future[49];
  EXPECT_NEAR(end.x(), r.tracks[0].at(refs[2].frame + 50)->x, 1e-9);
  EXPECT_NEAR(end.y(), r.tracks[0].at(refs[2].frame + 50)->y, 1e-9);
}

TEST(Samples, StrideCountsFromTheRecordingsFirstFrameAndPartialFutures) {
  // Present in frames 13..99 of 100.
  const std::vector<Recording> recs = {straight_line(0, 0, 0, 5, 13, 87, 100)};
  std::set<std::int64_t> frames;
  for (const SampleRef& r : enumerate_samples(recs)) frames.insert(r.frame);
  EXPECT_EQ(frames, (std::set<std::int64_t>{30, 40}));  // t-10 >= 13, t+50 <= 99, t on the 10-grid
  SampleOptions o;
  o.partial_future = true;
  frames.clear();
  for (const SampleRef& r : enumerate_samples(recs, o)) frames.insert(r.frame);
  EXPECT_EQ(frames, (std::set<std::int64_t>{30, 40, 50, 60, 70, 80, 90}));
  const Sample s = make_sample(recs, SampleRef{0, 0, 80}, o);
  std::size_t avail = 0;
  for (std::uint8_t a : s.future_avail) avail += a;
  EXPECT_EQ(avail, 19u);  // frames 81..99
  EXPECT_EQ(s.future_avail[18], 1);
  EXPECT_EQ(s.future_avail[19], 0);
  EXPECT_EQ(s.future[19], Eigen::Vector2d::Zero());
  o.partial_history = true;
  o.stride = 1;
  EXPECT_EQ(enumerate_samples(recs, o).front().frame, 13);
  o.types = {"truck"};
  EXPECT_TRUE(enumerate_samples(recs, o).empty());
}

TEST(Samples, WindowInRecordingLeavesOutTheRecordingsFirstFramesOnly) {
  // One car from frame 0, one that appears at frame 25: with gaps allowed, t = 0 (no history
  // window at all) is left out, the newcomer at t = 30 (4 of its 10 history states) stays.
  std::vector<Recording> recs = {straight_line(0, 0, 0, 5, 0, 100, 100)};
  recs[0].tracks.push_back(straight_line(0, 5, 0, 5, 25, 75, 100).tracks[0]);
  recs[0].tracks.back().id = "b";
  recs[0].index_frames();
  SampleOptions o;
  o.partial_history = o.partial_future = true;
  std::set<std::pair<std::uint32_t, std::int64_t>> all, within;
  for (const SampleRef& r : enumerate_samples(recs, o)) all.insert({r.track, r.frame});
  o.window_in_recording = true;
  for (const SampleRef& r : enumerate_samples(recs, o)) within.insert({r.track, r.frame});
  EXPECT_TRUE(all.count({0, 0}));
  EXPECT_FALSE(within.count({0, 0}));
  EXPECT_TRUE(within.count({0, 10}));
  EXPECT_TRUE(within.count({1, 30}));
  EXPECT_EQ(all.size(), within.size() + 1);
}

TEST(Split, TimeBlocksNeverShareAWindow) {
  const std::vector<Recording> recs = {straight_line(0, 0, 0, 5, 0, 3000, 3000)};
  SampleOptions so;
  so.stride = 1;
  const std::vector<SampleRef> refs = enumerate_samples(recs, so);
  const SplitPlan plan = plan_splits(recs, so);
  ASSERT_FALSE(plan.by_scene);
  std::map<Split, std::pair<std::int64_t, std::int64_t>> span;  // the frames each split's windows use
  std::map<Split, std::size_t> count;
  for (const SampleRef& r : refs) {
    const Split s = split_of(plan, r);
    ++count[s];
    if (s == Split::None) continue;
    auto [it, fresh] = span.try_emplace(s, r.frame - 10, r.frame + 50);
    if (!fresh) it->second = {std::min(it->second.first, r.frame - 10), std::max(it->second.second, r.frame + 50)};
  }
  ASSERT_EQ(span.size(), 3u);
  const auto& tr = span[Split::Train];
  const auto& va = span[Split::Val];
  const auto& te = span[Split::Test];
  EXPECT_LT(tr.second, va.first);
  EXPECT_LT(va.second, te.first);
  EXPECT_EQ(tr.first, 0);
  EXPECT_EQ(te.second, 2999);
  // 70/15/15 of the frames; the windows straddling a boundary (60 per boundary) are dropped.
  EXPECT_EQ(count[Split::None], 120u);
  EXPECT_NEAR(static_cast<double>(count[Split::Train]) / refs.size(), 0.70, 0.02);
  EXPECT_NEAR(static_cast<double>(count[Split::Val]) / refs.size(), 0.15, 0.02);
  EXPECT_EQ(select_split(plan, refs, Split::Test).size(), count[Split::Test]);
}

TEST(Split, ByScene) {
  std::vector<Recording> recs;
  for (int i = 0; i < 20; ++i) {
    recs.push_back(straight_line(0, 0, 0, 5, 0, 100, 100));
    recs.back().scene_id = "scene" + std::to_string(i);
  }
  const SplitPlan plan = plan_splits(recs);
  ASSERT_TRUE(plan.by_scene);
  std::map<Split, int> n;
  for (Split s : plan.scene) ++n[s];
  EXPECT_EQ(n[Split::Train], 14);
  EXPECT_EQ(n[Split::Val], 3);
  EXPECT_EQ(n[Split::Test], 3);
  // Every sample of a scene goes where its scene goes; the same seed deals the same way.
  for (const SampleRef& r : enumerate_samples(recs)) EXPECT_EQ(split_of(plan, r), plan.scene[r.recording]);
  EXPECT_EQ(plan_splits(recs).scene, plan.scene);
  SplitOptions other;
  other.seed = 99;
  EXPECT_NE(plan_splits(recs, {}, other).scene, plan.scene);
  EXPECT_EQ(parse_split("val"), Split::Val);
  EXPECT_STREQ(split_name(Split::Test), "test");
}

TEST(Split, InteractionRecordingInTimeBlocks) {
  CATF_SHARED_OR_SKIP(path, "interaction/vehicle_tracks_000.csv");
  const std::vector<Recording> recs = read_tracks(path);
  const SplitPlan plan = plan_splits(recs);
  ASSERT_FALSE(plan.by_scene);
  EXPECT_EQ(plan.blocks[0].begin, (std::vector<std::int64_t>{0, 2105, 2556, 3007}));
  std::map<Split, std::size_t> n;
  for (const SampleRef& r : enumerate_samples(recs)) ++n[split_of(plan, r)];
  // Recomputed in Python from the CSV with the same rule.
  EXPECT_EQ(n[Split::Train], 635u);
  EXPECT_EQ(n[Split::Val], 63u);
  EXPECT_EQ(n[Split::Test], 258u);
  EXPECT_EQ(n[Split::None], 19u);
}
