// Recordings as the feasibility report's inputs: predictions matched to tracks, which agents are
// obstacles, and the recorded futures of the shared data passing the kinematic and collision checks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "catf/dataset/error.h"
#include "catf/dataset/feasibility_inputs.h"
#include "catf/dataset/readers.h"
#include "catf/map/grid_index.h"
#include "catf/map/load.h"
#include "test_support.h"

namespace cd = catf::dataset;
namespace cf = catf::feasibility;

namespace {

const std::string kHead = "track_id,frame_id,timestamp_ms,agent_type,x,y,vx,vy,psi_rad,length,width\n";

// Frames 1..frames (10 Hz) of: "mover" at 10 m/s along y = 0 from x = 0; "parked" standing at
// (60, 0) throughout; "queued" standing at (30, 10) from frame frames - 20 on (2 s), moving
// before; "kerb" standing at (20, 30), off the road of road_map() below.
std::string tracks(int frames) {
  std::string out = kHead;
  auto row = [&](const char* id, int f, double x, double y, double vx) {
    out += std::string(id) + "," + std::to_string(f) + "," + std::to_string(f * 100) + ",car," + std::to_string(x) + "," +
           std::to_string(y) + "," + std::to_string(vx) + ",0,0,4.5,1.8\n";
  };
  for (int f = 1; f <= frames; ++f) {
    row("mover", f, 1.0 * (f - 1), 0.0, 10.0);
    row("parked", f, 60.0, 0.0, 0.0);
    const int stop = frames - 20;
    row("queued", f, f < stop ? 30.0 - 1.0 * (stop - f) : 30.0, 10.0, f < stop ? 10.0 : 0.0);
    row("kerb", f, 20.0, 30.0, 0.0);
  }
  return out;
}

cf::Predictions one_hypothesis(const std::string& scene, const std::string& agent, const std::vector<catf::map::Point>& w) {
  cf::Predictions p;
  cf::AgentPrediction a;
  a.scene_id = scene, a.agent_id = agent, a.steps = w.size(), a.modes = {0}, a.confidences = {1.0};
  p.agents.push_back(a);
  p.waypoints = w;
  return p;
}

}  // namespace

TEST(FeasibilityInputs, SceneIdsSplitAtTheirLastAtSign) {
  const auto at = cd::split_scene_frame("DR_USA_Intersection_EP1/vehicle_tracks_000@110");
  ASSERT_TRUE(at.has_value());
  EXPECT_EQ(at->recording, "DR_USA_Intersection_EP1/vehicle_tracks_000");
  EXPECT_EQ(at->frame, 110);
  EXPECT_EQ(cd::split_scene_frame("a@b@-3")->recording, "a@b");
  EXPECT_EQ(cd::split_scene_frame("a@b@-3")->frame, -3);
  for (const char* bad : {"scene", "scene@", "scene@12x", "scene@x12"}) EXPECT_FALSE(cd::split_scene_frame(bad)) << bad;
}

TEST(FeasibilityInputs, PredictionsMeetTheirTracksAndParkedCarsAreObstacles) {
  const std::vector<cd::Recording> recs = cd::parse_interaction_csv(tracks(150), "/data/LOC/vehicle_tracks_007.csv");
  catf::map::DrivableMap road;
  catf::map::Polygon lane;
  lane.outer = {{-10, -5}, {200, -5}, {200, 15}, {-10, 15}};
  catf::map::add_polygon(road, lane);
  const catf::map::GridIndex index = catf::map::GridIndex::build(road);
  // The mover's hypothesis at frame 140 (x = 139), straight on at 10 m/s, named as catf eval
  // --pred-out names it: the tail of the tracks' path without extension, @ the frame.
  std::vector<catf::map::Point> on;
  for (int t = 1; t <= 30; ++t) on.push_back({139.0 + t, 0.0});
  const cf::Predictions p = one_hypothesis("LOC/vehicle_tracks_007@140", "mover", on);
  const cd::FeasibilityInputs in = cd::feasibility_inputs(p, recs, std::nullopt, &index);
  ASSERT_EQ(in.agents.size(), 1u);
  EXPECT_TRUE(in.agents[0].known);
  EXPECT_DOUBLE_EQ(in.agents[0].start.position.x, 139.0);
  EXPECT_DOUBLE_EQ(in.agents[0].start.vx, 10.0);
  ASSERT_EQ(in.scenes.size(), 1u);
  // Obstacles: parked (10 s still) and kerb (off the road); queued has stood for 2 s only.
  std::vector<std::string> ids = in.scenes[0].ids();
  std::sort(ids.begin(), ids.end());
  EXPECT_EQ(ids, (std::vector<std::string>{"kerb", "parked"}));
  // Through the parked car from frame 40 (x = 39) it collides: the scene by its id and a frame.
  std::vector<catf::map::Point> through;
  for (int t = 1; t <= 30; ++t) through.push_back({39.0 + t, 0.0});
  const cf::Predictions q = one_hypothesis("vehicle_tracks_007", "mover", through);
  catf::test::expect_error<cd::DataError>([&] { cd::feasibility_inputs(q, recs); }, {"do not say their frame", "--frame"});
  cd::ObstacleOptions three_seconds;  // at frame 40 "parked" has stood for 3.9 s
  three_seconds.stationary_for = 3.0;
  EXPECT_EQ(cd::feasibility_inputs(q, recs, 40, &index).stationary_agents, 1u) << "kerb only: parked for 3.9 s < 10 s";
  const cd::FeasibilityInputs at40 = cd::feasibility_inputs(q, recs, 40, &index, three_seconds);
  cf::FeasibilityOptions o;
  const std::vector<std::uint8_t> none(q.waypoints.size(), 0);
  EXPECT_EQ(cf::check_hypotheses(q, none, at40.agents, at40.scenes, o)[0], cf::kHypothesisCollides);
  // Unknown agents and unknown scenes are left to the road test.
  const cd::FeasibilityInputs other = cd::feasibility_inputs(one_hypothesis("elsewhere@1", "mover", on), recs);
  EXPECT_FALSE(other.agents[0].known);
  EXPECT_EQ(other.agents_with_track, 0u);
}

// A queue's cars are no obstacles for each other, and everything else still is. All stand still
// for the whole 15 s: "lead" at (60, 0), "follower" 8 m behind it, "beside" in the next lane,
// "lot" on the follower's axis beyond the road's end (off the road: a parked car); "mover"
// drives along y = 0 at 10 m/s, at x = 39 at t (frame 120).
TEST(FeasibilityInputs, AQueuesCarsAreNoObstaclesForEachOther) {
  std::string csv = kHead;
  auto row = [&](const char* id, int f, double x, double y, double vx) {
    csv += std::string(id) + "," + std::to_string(f) + "," + std::to_string(f * 100) + ",car," + std::to_string(x) + "," +
           std::to_string(y) + "," + std::to_string(vx) + ",0,0,4.5,1.8\n";
  };
  for (int f = 1; f <= 150; ++f) {
    row("lead", f, 60.0, 0.0, 0.0);
    row("follower", f, 52.0, 0.0, 0.0);
    row("beside", f, 52.0, 3.5, 0.0);
    row("lot", f, 230.0, 0.0, 0.0);
    row("mover", f, -80.0 + 1.0 * (f - 1), 0.0, 10.0);
  }
  const std::vector<cd::Recording> recs = cd::parse_interaction_csv(csv, "/data/LOC/vehicle_tracks_009.csv");
  catf::map::DrivableMap road;
  catf::map::Polygon lane;
  lane.outer = {{-10, -5}, {200, -5}, {200, 8}, {-10, 8}};
  catf::map::add_polygon(road, lane);
  const catf::map::GridIndex index = catf::map::GridIndex::build(road);
  auto line = [](double x0, double y0, double x1, double y1) {
    std::vector<catf::map::Point> w;
    for (int t = 1; t <= 50; ++t) w.push_back({x0 + (x1 - x0) * t / 50.0, y0 + (y1 - y0) * t / 50.0});
    return w;
  };
  auto collides = [&](const char* agent, const std::vector<catf::map::Point>& w, const cd::ObstacleOptions& o) {
    const cf::Predictions p = one_hypothesis("LOC/vehicle_tracks_009@120", agent, w);
    const cd::FeasibilityInputs in = cd::feasibility_inputs(p, recs, std::nullopt, &index, o);
    EXPECT_EQ(in.stationary_agents, 4u);
    const std::vector<std::uint8_t> none(p.waypoints.size(), 0);
    return (cf::check_hypotheses(p, none, in.agents, in.scenes, cf::FeasibilityOptions{})[0] & cf::kHypothesisCollides) != 0;
  };
  const cd::ObstacleOptions queues, off = [] {
    cd::ObstacleOptions o;
    o.queue_lateral = 0.0;
    return o;
  }();
  EXPECT_FALSE(collides("follower", line(52, 0, 75, 0), queues)) << "moving up into the lead's place";
  EXPECT_TRUE(collides("follower", line(52, 0, 75, 0), off));
  EXPECT_TRUE(collides("mover", line(39, 0, 75, 0), queues)) << "a moving car drives into the standing queue";
  EXPECT_TRUE(collides("follower", line(52, 0, 52, 3.5), queues)) << "into the car beside it";
  EXPECT_TRUE(collides("follower", line(80, 0, 240, 0), queues)) << "through the car parked off the road";
  // The queue's test: in line means on the axis, ahead or behind, heading along it, and no gap
  // wider than 20 m before it.
  const cf::StationaryAgents scene({{{0, 0}, 0.0, 4.5, 1.8}, {{8, 1.0}, 0.1, 4.5, 1.8}, {{-9, -1.2}, 3.1, 4.5, 1.8},
                                    {{8, 2.0}, 0.0, 4.5, 1.8}, {{5, 0}, 1.57, 4.5, 1.8}, {{26, 0.5}, 0.0, 4.5, 1.8},
                                    {{60, 0}, 0.0, 4.5, 1.8}},
                                   {"me", "ahead", "behind, flipped", "next lane", "across", "two ahead", "far ahead"});
  EXPECT_EQ(scene.in_line_with(scene.boxes()[0], 1.5, 20.0), (std::vector<std::uint32_t>{0, 1, 2, 5}));
  EXPECT_EQ(scene.in_line_with(scene.boxes()[0], 1.5, 1e9), (std::vector<std::uint32_t>{0, 1, 2, 5, 6}));
  EXPECT_EQ(scene.in_line_with(scene.boxes()[0], 1.5, 8.5), (std::vector<std::uint32_t>{0, 1}));
}

// Every recorded future (5 s, every 10th frame) of one shared recording per kind, given as a
// one-hypothesis prediction: at most 0.5 % fail the kinematic check or hit a stationary agent.
TEST(FeasibilityInputs, RecordedFuturesPassTheKinematicAndCollisionChecks) {
  struct Set {
    std::string map, tracks;
  };
  const std::vector<Set> sets = {
      {"interaction/maps/DR_USA_Intersection_GL.osm", "interaction/recorded_trackfiles/DR_USA_Intersection_GL/vehicle_tracks_000.csv.gz"},
      {"waymo/map_tfrecord-00069-of-01000_123.geojson.gz", "waymo/tracks_tfrecord-00069-of-01000_123.csv.gz"},
      {"commonroad/ngsim_us101/USA_US101-1_1_T-1.xml.gz", "commonroad/ngsim_us101/USA_US101-1_1_T-1.xml.gz"}};
  for (const Set& s : sets) {
    CATF_SHARED_OR_SKIP(map_path, s.map);
    CATF_SHARED_OR_SKIP(tracks_path, s.tracks);
    const catf::map::DrivableMap map = catf::map::load_map(map_path);
    const catf::map::GridIndex index = catf::map::GridIndex::build(map);
    const std::vector<cd::Recording> recs = cd::read_tracks(tracks_path);
    const cd::Recording& rec = recs.at(0);
    cf::Predictions p;
    for (const cd::Track& t : rec.tracks)
      for (std::int64_t f = t.first_frame; f + 50 < t.end_frame(); f += 10) {
        bool whole = true;
        for (std::int64_t k = 0; k <= 50; ++k) whole = whole && t.has(f + k);
        if (!whole) continue;
        cf::AgentPrediction a;
        a.scene_id = rec.scene_id + "@" + std::to_string(f + rec.first_frame_id);
        a.agent_id = t.id, a.steps = 50, a.modes = {0}, a.confidences = {1.0}, a.offset = p.waypoints.size();
        for (std::int64_t k = 1; k <= 50; ++k) p.waypoints.push_back({t.at(f + k)->x, t.at(f + k)->y});
        p.agents.push_back(a);
      }
    ASSERT_GT(p.agents.size(), 0u) << s.tracks;
    const cd::FeasibilityInputs in = cd::feasibility_inputs(p, recs, std::nullopt, &index);
    EXPECT_EQ(in.agents_with_track, p.agents.size()) << s.tracks;
    const std::vector<std::uint8_t> none(p.waypoints.size(), 0);
    const std::vector<std::uint8_t> f = cf::check_hypotheses(p, none, in.agents, in.scenes, cf::FeasibilityOptions{});
    const cf::FeasibilityReport r = cf::feasibility_report(p, none, f, {1});
    EXPECT_LE(r.rates[0].kinematic_rate, 0.005) << s.tracks << ": " << r.kinematic_hypotheses << " of " << p.agents.size();
    EXPECT_LE(r.rates[0].collision_rate, 0.005) << s.tracks << ": " << r.collision_hypotheses << " of " << p.agents.size();
    std::printf("%s: %zu futures, %zu stationary agents, kinematic %zu, collisions %zu\n", s.tracks.c_str(),
                p.agents.size(), in.stationary_agents, r.kinematic_hypotheses, r.collision_hypotheses);
  }
}
