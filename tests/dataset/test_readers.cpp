// Track readers on the shared data (counts recomputed independently by verify_counts.py: Python's
// csv, xml.etree, and libblosc through ctypes) and on hand-made files, good and bad.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>

#include "catf/dataset/readers.h"
#include "catf/dataset/samples.h"
#include "catf/dataset/stats.h"
#include "test_support.h"
#include "readers/zarr.h"

using namespace catf::dataset;

namespace {

std::string type_of(const Recording& r, const Track& t) { return r.type_names.at(t.type); }

void expect_error(const std::function<void()>& f, const std::string& needle) {
  catf::test::expect_error<DataError>(f, {needle});
}

}  // namespace

TEST(Interaction, SharedVehicleTracks) {
  CATF_SHARED_OR_SKIP(path, "interaction/vehicle_tracks_000.csv");
  const std::vector<Recording> recs = read_tracks(path);
  ASSERT_EQ(recs.size(), 1u);
  const Recording& r = recs[0];
  const TrackStats s = compute_stats(recs);
  EXPECT_EQ(s.tracks, 74u);
  EXPECT_EQ(s.states, 14118u);
  EXPECT_EQ(s.frames, 3007u);
  EXPECT_NEAR(s.duration_s, 300.6, 1e-9);
  EXPECT_EQ(s.tracks_per_type.at("car"), 74u);
  EXPECT_EQ(s.samples, 975u);
  EXPECT_EQ(r.scene_id, "vehicle_tracks_000");
  EXPECT_DOUBLE_EQ(r.dt, 0.1);
  EXPECT_EQ(r.first_frame_id, 1);
  // The file's first row: 1,1,100,car,965.783,988.577,-6.7,0.492,3.068,4.15,1.72
  const Track& t = r.tracks[static_cast<std::size_t>(r.find_track("1"))];
  const AgentState* a = t.at(0);
  ASSERT_NE(a, nullptr);
  EXPECT_DOUBLE_EQ(a->x, 965.783);
  EXPECT_DOUBLE_EQ(a->y, 988.577);
  EXPECT_DOUBLE_EQ(a->vx, -6.7);
  EXPECT_DOUBLE_EQ(a->vy, 0.492);
  EXPECT_DOUBLE_EQ(a->heading, 3.068);
  EXPECT_DOUBLE_EQ(a->length, 4.15);
  EXPECT_DOUBLE_EQ(a->width, 1.72);
  EXPECT_EQ(type_of(r, t), "car");
  // Presence index agrees with the tracks.
  std::size_t indexed = 0;
  for (std::int64_t f = 0; f < r.frame_count; ++f) indexed += static_cast<std::size_t>(r.frame_end(f) - r.frame_begin(f));
  EXPECT_EQ(indexed, 14118u);
}

TEST(Interaction, HandMadeColumnsGapsAndCases) {
  const std::string text =
      "case_id,track_id,frame_id,timestamp_ms,agent_type,x,y,vx,vy,psi_rad,length,width\n"
      "1,7,6,600,car,1,2,1,0,0,4,2\n"
      "1,7,7,700,car,1.1,2,1,0,0,4,2\n"
      "1,7,10,1000,car,1.4,2,1,0,0,4,2\n"
      "2,7,10,1000,truck,5,5,0,0,1,9,2.5\n";
  const std::vector<Recording> recs = parse_interaction_csv(text, "cases.csv");
  ASSERT_EQ(recs.size(), 2u);
  EXPECT_EQ(recs[0].scene_id, "cases_case1");
  EXPECT_EQ(recs[0].frame_count, 5);  // frames 6..10
  const Track& t = recs[0].tracks.at(0);
  EXPECT_EQ(t.observed(), 3u);
  EXPECT_TRUE(t.has(0) && t.has(1) && !t.has(2) && !t.has(3) && t.has(4));
  EXPECT_EQ(type_of(recs[1], recs[1].tracks.at(0)), "truck");
  // Columns in another order, no velocity or heading: derived from the positions.
  const std::vector<Recording> ped = parse_interaction_csv("x,y,frame_id,track_id\n0,0,1,p1\n1,0,2,p1\n2,0,3,p1\n", "ped.csv");
  const AgentState* mid = ped[0].tracks[0].at(1);
  EXPECT_NEAR(mid->vx, 10.0, 1e-9);  // 1 m per 0.1 s
  EXPECT_NEAR(mid->heading, 0.0, 1e-12);
}

TEST(Interaction, BenchmarkCasesHaveAPresentAndAgentsToPredict) {
  // Two cases of frames 1..40 of the benchmark's validation file: track 1 a car seen throughout,
  // track 2 a car that leaves after frame 30, P3 a pedestrian (empty psi_rad, length and width).
  std::string text = "case_id,track_id,frame_id,timestamp_ms,agent_type,x,y,vx,vy,psi_rad,length,width\n";
  for (const char* c : {"1.0", "2.0"})
    for (int f = 1; f <= 40; ++f) {
      const std::string fr = std::to_string(f), ts = std::to_string(100 * f), x = std::to_string(f);
      text += std::string(c) + ",1," + fr + "," + ts + ",car," + x + ",0,10,0,0,4.5,1.8\n";
      if (f <= 30) text += std::string(c) + ",2," + fr + "," + ts + ",car," + x + ",5,10,0,0,4.5,1.8\n";
      text += std::string(c) + ",P3," + fr + "," + ts + ",pedestrian/bicycle," + x + ",9,1,0,,,\n";
    }
  const std::vector<Recording> recs = parse_interaction_csv(text, "DR_CHN_Merging_ZS0_val.csv");
  ASSERT_EQ(recs.size(), 2u);
  EXPECT_EQ(recs[0].scene_id, "DR_CHN_Merging_ZS0_case1");  // "1.0" is case 1; the split suffix dropped
  EXPECT_EQ(recs[1].scene_id, "DR_CHN_Merging_ZS0_case2");
  EXPECT_EQ(recs[0].present_frame, 9);  // frame 10, local from frame 1
  // Without track_to_predict: every vehicle seen in all 40 frames.
  EXPECT_TRUE(recs[0].tracks[0].to_predict);
  EXPECT_FALSE(recs[0].tracks[1].to_predict);
  EXPECT_FALSE(recs[0].tracks[2].to_predict);
  EXPECT_GT(recs[0].tracks[2].at(5)->length, 0.0);  // a person's extent, the heading from its motion
  EXPECT_NEAR(recs[0].tracks[2].at(5)->heading, 0.0, 1e-9);
  // Samples: the agents to predict at the present only, whatever the stride and the history.
  SampleOptions o;
  o.future = 30;
  const std::vector<SampleRef> refs = enumerate_samples(recs, o);
  ASSERT_EQ(refs.size(), 2u);
  EXPECT_EQ(refs[0].frame, 9);
  EXPECT_EQ(refs[0].track, 0u);
  EXPECT_FALSE(is_sample(recs[0], 0, 19, o));

  // The test files' track_to_predict column chooses instead (1 s observed: frames 1..10).
  const std::string obs = "case_id,track_id,frame_id,timestamp_ms,agent_type,x,y,vx,vy,psi_rad,length,width,"
                          "interesting_agent,track_to_predict\n"
                          "3,4,9,900,car,0,0,1,0,0,4,2,0,0\n3,4,10,1000,car,0.1,0,1,0,0,4,2,0,0\n"
                          "3,5,9,900,car,0,4,1,0,0,4,2,1,1\n3,5,10,1000,car,0.1,4,1,0,0,4,2,1,1\n";
  const std::vector<Recording> test = parse_interaction_csv(obs, "DR_CHN_Merging_ZS0_obs.csv");
  ASSERT_EQ(test.size(), 1u);
  EXPECT_FALSE(test[0].tracks[0].to_predict);
  EXPECT_TRUE(test[0].tracks[1].to_predict);
  // A case without its present frame 10 is an error naming the file and the case.
  catf::test::expect_error<DataError>(
      [] { parse_interaction_csv("case_id,track_id,frame_id,x,y\n7,1,1,0,0\n7,1,2,1,0\n", "short.csv"); },
      {"short.csv", "case 7", "frame 10"});
}

TEST(Interaction, WriteReadRoundTrip) {
  const std::string text = "track_id,frame_id,timestamp_ms,agent_type,x,y,vx,vy,psi_rad,length,width\n"
                           "3,10,1000,car,1.250,-2.500,0.100,0.200,0.300,4.50,1.80\n"
                           "3,11,1100,car,1.260,-2.480,0.100,0.200,0.300,4.50,1.80\n";
  const Recording r = parse_interaction_csv(text, "a.csv").at(0);
  EXPECT_EQ(format_interaction_csv(r), text);
  const auto dir = catf::test::temp_dir("interaction_write");
  write_interaction_csv((dir / "out.csv").string(), r);
  EXPECT_EQ(format_interaction_csv(read_interaction_csv((dir / "out.csv").string()).at(0)), text);
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1u);  // no temporary left behind
  std::filesystem::remove_all(dir);
}

TEST(Interaction, BadInputNamesFileLineAndField) {
  const std::string head = "track_id,frame_id,timestamp_ms,agent_type,x,y,vx,vy,psi_rad,length,width\n";
  expect_error([&] { parse_interaction_csv(head + "1,1,100,car,nan,0,0,0,0,4,2\n", "f.csv"); }, "f.csv:2: field 'x'");
  expect_error([&] { parse_interaction_csv(head + "1,1,100,car,1,0,0,0,0,4,2\n1,x,200,car,1,0,0,0,0,4,2\n", "f.csv"); },
               "f.csv:3: field 'frame_id'");
  expect_error([&] { parse_interaction_csv(head + "1,1,100,car,1,0,0\n", "f.csv"); }, "f.csv:2: has 7 fields");
  expect_error([&] { parse_interaction_csv(head + "1,1,100,car,1,0,0,0,0,4,2\n1,1,100,car,2,0,0,0,0,4,2\n", "f.csv"); },
               "frame 1 twice");
  expect_error([&] { parse_interaction_csv("track_id,x,y\n1,0,0\n", "f.csv"); }, "no column 'frame_id'");
  expect_error([&] { parse_interaction_csv("", "f.csv"); }, "empty");
  expect_error([&] { parse_interaction_csv(head, "f.csv"); }, "no rows");
  expect_error([&] { parse_interaction_csv(head + "1,1,100,car,1,0,0,0,inf,4,2\n", "f.csv"); }, "field 'psi_rad'");
  expect_error([&] { read_tracks("/nonexistent/tracks.csv"); }, "/nonexistent/tracks.csv");
  // Two rows ten million frames apart would take a state for every frame between (800 MB).
  expect_error([&] { parse_interaction_csv(head + "1,1,100,car,1,0,0,0,0,4,2\n1,10000000,200,car,2,0,0,0,0,4,2\n", "f.csv"); },
               "f.csv:3: track 1 spans 10000000 frames with 2 rows");
  // A long recording with gaps stays readable.
  EXPECT_EQ(parse_interaction_csv(head + "1,1,100,car,1,0,0,0,0,4,2\n1,500000,200,car,2,0,0,0,0,4,2\n", "f.csv")[0].frame_count,
            500000);
}

TEST(CommonRoad, SharedUs101) {
  CATF_SHARED_OR_SKIP(path, "commonroad/USA_US101-4_1_T-1.xml");
  const std::vector<Recording> recs = read_tracks(path);
  ASSERT_EQ(recs.size(), 1u);
  const Recording& r = recs[0];
  const TrackStats s = compute_stats(recs);
  EXPECT_EQ(s.tracks, 22u);
  EXPECT_EQ(s.states, 1271u);
  EXPECT_EQ(s.frames, 101u);
  EXPECT_NEAR(s.duration_s, 10.0, 1e-9);
  EXPECT_EQ(s.tracks_per_type.at("car"), 22u);
  EXPECT_EQ(s.samples, 37u);
  EXPECT_EQ(r.scene_id, "USA_US101-4_1_T-1");
  // Obstacle 373: initial state (20.8465, -38.8751), orientation -0.74444, speed 16.322 at time 0;
  // its last trajectory state at time 7: (29.3144, -47.0221), -0.7978, 16.7762.
  const Track& t = r.tracks[static_cast<std::size_t>(r.find_track("373"))];
  ASSERT_EQ(t.states.size(), 8u);
  EXPECT_EQ(t.first_frame, 0);
  EXPECT_DOUBLE_EQ(t.states[0].x, 20.8465);
  EXPECT_DOUBLE_EQ(t.states[0].y, -38.8751);
  EXPECT_DOUBLE_EQ(t.states[0].heading, -0.74444);
  EXPECT_NEAR(t.states[0].vx, 16.322 * std::cos(-0.74444), 1e-12);
  EXPECT_NEAR(t.states[0].vy, 16.322 * std::sin(-0.74444), 1e-12);
  EXPECT_DOUBLE_EQ(t.states[0].length, 4.7244);
  EXPECT_DOUBLE_EQ(t.states[0].width, 2.1031);
  EXPECT_DOUBLE_EQ(t.states[7].x, 29.3144);
  EXPECT_DOUBLE_EQ(t.states[7].y, -47.0221);
  EXPECT_NEAR(std::hypot(t.states[7].vx, t.states[7].vy), 16.7762, 1e-12);
}

TEST(CommonRoad, Format2018bObstaclesAndBadInput) {
  const std::string doc = R"(<?xml version="1.0"?>
<commonRoad commonRoadVersion="2018b" benchmarkID="HAND-1" timeStepSize="0.2">
  <obstacle id="10"><role>static</role><type>parkedVehicle</type>
    <shape><rectangle><length>4</length><width>2</width></rectangle></shape>
    <initialState><position><point><x>0</x><y>0</y></point></position><orientation><exact>0</exact></orientation><time><exact>0</exact></time></initialState>
  </obstacle>
  <obstacle id="11"><role>dynamic</role><type>bicycle</type>
    <shape><circle><radius>0.5</radius></circle></shape>
    <trajectory>
      <state><position><point><x>0</x><y>0</y></point></position><orientation><exact>0</exact></orientation><time><exact>2</exact></time></state>
      <state><position><point><x>1</x><y>0</y></point></position><orientation><intervalStart>0.1</intervalStart><intervalEnd>0.3</intervalEnd></orientation><time><exact>3</exact></time></state>
      <state><position><point><x>2</x><y>0</y></point></position><orientation><exact>0</exact></orientation><time><exact>4</exact></time></state>
    </trajectory>
  </obstacle>
</commonRoad>)";
  const Recording r = parse_commonroad(doc, "hand.xml");
  ASSERT_EQ(r.tracks.size(), 1u);  // the static obstacle is not a track
  EXPECT_EQ(r.scene_id, "HAND-1");
  EXPECT_DOUBLE_EQ(r.dt, 0.2);
  EXPECT_EQ(r.first_frame_id, 2);
  EXPECT_EQ(r.frame_count, 3);
  const Track& t = r.tracks[0];
  EXPECT_EQ(r.type_names[t.type], "bicycle");
  EXPECT_DOUBLE_EQ(t.states[0].length, 1.0);
  EXPECT_NEAR(t.states[1].heading, 0.2, 1e-12);  // interval midpoint
  EXPECT_NEAR(t.states[1].vx, 5.0, 1e-9);         // no velocity given: 2 m over 0.4 s

  expect_error([&] { parse_commonroad("<commonRoad><dynamicObstacle", "bad.xml"); }, "bad.xml:1: malformed XML");
  std::string nan = doc;
  nan.replace(nan.find("<x>1</x>"), 8, "<x>nan</x>");
  expect_error([&] { parse_commonroad(nan, "nan.xml"); }, "nan.xml:11: obstacle 11 trajectory state 1 <x>: 'nan' is not a finite number");
  std::string dup = doc;
  dup.replace(dup.find("<exact>3</exact>"), 16, "<exact>2</exact>");
  expect_error([&] { parse_commonroad(dup, "dup.xml"); }, "time step 2 twice");
  expect_error([&] { parse_commonroad("<commonRoad/>", "empty.xml"); }, "no dynamic obstacles");
  // Two states thirty million steps apart: a state for every step between would take 2.4 GB.
  std::string far = doc;
  far.replace(far.find("<exact>4</exact>"), 16, "<exact>30000000</exact>");
  expect_error([&] { parse_commonroad(far, "far.xml"); }, "far.xml: track 11 spans 29999999 frames with 3 rows");
}

TEST(Tracks, SpansAreBoundedByTheRowsEachAndInAll) {
  SpanBudget one("f.csv");
  one.track("a", 0, 1048575 + 64, 1);  // 64 a row and 2^20 more: allowed
  expect_error([&] { one.track("b", 0, 1048576 + 128, 2, 7); }, "f.csv:7: track b spans 1048705 frames with 2 rows");
  // Each track within its own bound, but together far beyond: 100 tracks of 2 rows, 10^6 frames each.
  SpanBudget many("z.zarr");
  expect_error([&] { for (int k = 0; k < 100; ++k) many.track(std::to_string(k), 0, 999999, 2); },
               "z.zarr: the tracks up to 1 span 2000000 frames in all with 4 rows");
  // The recording's frames: two one-row tracks 5 x 10^8 frames apart (a 4 GB frame index).
  SpanBudget apart("s.csv");
  apart.track("1", 0, 0, 1);
  apart.track("2", 536870000, 536870000, 1);
  expect_error([&] { apart.recording(0, 536870000); }, "s.csv: its frames span 536870001 frames with 2 rows");
  expect_error([&] { apart.tracks_frames(); }, "s.csv: its frames span 536870001 frames with 2 rows");
  SpanBudget close("c.csv");
  close.track("1", 7, 9, 3);
  close.track("2", 4, 5, 2);
  EXPECT_EQ(close.tracks_frames(), (std::pair<std::int64_t, std::int64_t>{4, 9}));
  expect_error([&] { apart.track("3", INT64_MIN, INT64_MAX, 1); }, "track 3 spans more than 2^40 frames");
  apart.recording(0, 1000);  // well within
}

TEST(CommonRoad, UncertainStatesAreReadAtTheirCentreAndCounted) {
  // As in the 2018b highway recordings (DEU_A9-*): the initial state's position is a rectangle,
  // its orientation and velocity intervals; a trajectory state with a circle; exact states too.
  const std::string doc = R"(<?xml version="1.0"?>
<commonRoad commonRoadVersion="2018b" benchmarkID="DEU_A9-2_1_T-1" timeStepSize="0.1">
  <obstacle id="3536"><role>dynamic</role><type>car</type>
    <shape><rectangle><length>4.5</length><width>1.8</width></rectangle></shape>
    <initialState>
      <position><rectangle><length>1.0</length><width>0.5</width><orientation>0.0</orientation>
        <center><x>100.0</x><y>-4.0</y></center></rectangle></position>
      <orientation><intervalStart>-0.02</intervalStart><intervalEnd>0.06</intervalEnd></orientation>
      <time><exact>0</exact></time>
      <velocity><intervalStart>29.0</intervalStart><intervalEnd>31.0</intervalEnd></velocity>
      <acceleration><intervalStart>-1</intervalStart><intervalEnd>1</intervalEnd></acceleration>
    </initialState>
    <trajectory>
      <state><position><circle><radius>0.3</radius><center><x>103.0</x><y>-4.0</y></center></circle></position>
        <orientation><exact>0</exact></orientation><time><exact>1</exact></time><velocity><exact>30</exact></velocity></state>
      <state><position><point><x>106.0</x><y>-4.0</y></point></position>
        <orientation><exact>0</exact></orientation><time><exact>2</exact></time><velocity><exact>30</exact></velocity></state>
      <state><position><polygon><point><x>108</x><y>-5</y></point><point><x>110</x><y>-5</y></point>
        <point><x>110</x><y>-3</y></point><point><x>108</x><y>-3</y></point></polygon></position>
        <orientation><exact>0</exact></orientation><time><exact>3</exact></time><velocity><exact>30</exact></velocity></state>
    </trajectory>
  </obstacle>
</commonRoad>)";
  const Recording r = parse_commonroad(doc, "DEU_A9-2_1_T-1.xml");
  ASSERT_EQ(r.tracks.size(), 1u);
  EXPECT_EQ(r.frame_count, 4);
  EXPECT_EQ(r.approximate_states, 3u);  // the rectangle, the circle and the polygon
  const Track& t = r.tracks[0];
  EXPECT_EQ(t.id, "3536");
  EXPECT_DOUBLE_EQ(t.states[0].x, 100.0);
  EXPECT_DOUBLE_EQ(t.states[0].y, -4.0);
  EXPECT_NEAR(t.states[0].heading, 0.02, 1e-12);                   // the interval's midpoint
  EXPECT_NEAR(std::hypot(t.states[0].vx, t.states[0].vy), 30.0, 1e-9);  // likewise
  EXPECT_DOUBLE_EQ(t.states[1].x, 103.0);
  EXPECT_DOUBLE_EQ(t.states[2].x, 106.0);
  EXPECT_DOUBLE_EQ(t.states[3].x, 109.0);  // the polygon's vertices' mean
  EXPECT_DOUBLE_EQ(t.states[3].y, -4.0);
  // A position given only by a lanelet cannot be placed: a clear error.
  std::string lanelet = doc;
  lanelet.replace(lanelet.find("<point><x>106.0</x><y>-4.0</y></point>"), 38, "<lanelet ref=\"7\"/>");
  expect_error([&] { parse_commonroad(lanelet, "lanelet.xml"); }, "obstacle 3536 trajectory state 1: <position> has no <point>");
}

TEST(L5kit, SharedSingleScene) {
  CATF_SHARED_OR_SKIP(path, "l5kit/single_scene.zarr");
  const std::vector<Recording> recs = read_tracks(path);
  ASSERT_EQ(recs.size(), 1u);
  const Recording& r = recs[0];
  const TrackStats s = compute_stats(recs);
  EXPECT_EQ(s.tracks, 1653u);
  EXPECT_EQ(s.states, 20802u);
  EXPECT_EQ(s.frames, 248u);
  EXPECT_NEAR(s.duration_s, 24.7, 1e-9);
  EXPECT_EQ(s.states_per_type.at("unknown"), 14666u);
  EXPECT_EQ(s.states_per_type.at("car"), 5749u);
  EXPECT_EQ(s.states_per_type.at("pedestrian"), 309u);
  EXPECT_EQ(s.states_per_type.at("cyclist"), 78u);
  EXPECT_EQ(s.tracks_per_type.at("unknown"), 1284u);
  EXPECT_EQ(s.tracks_per_type.at("car"), 329u);
  EXPECT_EQ(s.tracks_per_type.at("pedestrian"), 26u);
  EXPECT_EQ(s.tracks_per_type.at("cyclist"), 14u);
  EXPECT_EQ(s.samples, 207u);
  SampleOptions partial;
  partial.partial_future = true;
  EXPECT_EQ(enumerate_samples(recs, partial).size(), 1028u);
  // agents[0]: centroid (-655.0326538085938, 1059.1473388671875), extent 4.7534.. x 1.9044..,
  // yaw 2.26882.., velocity 0, track_id 1.
  const Track& t = r.tracks[static_cast<std::size_t>(r.find_track("1"))];
  ASSERT_TRUE(t.has(0));
  EXPECT_DOUBLE_EQ(t.at(0)->x, -655.0326538085938);
  EXPECT_DOUBLE_EQ(t.at(0)->y, 1059.1473388671875);
  EXPECT_DOUBLE_EQ(t.at(0)->length, static_cast<double>(4.753431797027588f));
  EXPECT_DOUBLE_EQ(t.at(0)->width, static_cast<double>(1.904444932937622f));
  EXPECT_DOUBLE_EQ(t.at(0)->heading, static_cast<double>(2.2688229084014893f));

  TrackReadOptions with_ego;
  with_ego.l5kit_ego = true;
  const Recording e = read_tracks(path, with_ego).at(0);
  const long ego = e.find_track("ego");
  ASSERT_GE(ego, 0);
  const Track& et = e.tracks[static_cast<std::size_t>(ego)];
  EXPECT_EQ(et.observed(), 248u);
  EXPECT_DOUBLE_EQ(et.at(0)->x, -664.1021118164062);
  EXPECT_DOUBLE_EQ(et.at(0)->y, 1069.4739990234375);
  EXPECT_NEAR(et.at(0)->heading, std::atan2(0.7537495493888855, -0.6570674180984497), 1e-12);
}

TEST(L5kit, BadZarrIsAClearError) {
  CATF_SHARED_OR_SKIP(path, "l5kit/single_scene.zarr");
  const auto dir = catf::test::temp_dir("zarr_bad");
  const auto copy = [&](const std::string& name) {
    std::filesystem::copy(path, dir / name, std::filesystem::copy_options::recursive);
    std::filesystem::permissions(dir / name, std::filesystem::perms::owner_all, std::filesystem::perm_options::add);
    for (const auto& e : std::filesystem::recursive_directory_iterator(dir / name))
      std::filesystem::permissions(e.path(), std::filesystem::perms::owner_all, std::filesystem::perm_options::add);
    return dir / name;
  };
  // A corrupted chunk.
  const auto corrupt = copy("corrupt.zarr");
  {
    std::fstream f(corrupt / "agents" / "0", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(0);
    f.write("\x7f\x7f\x7f\x7f\x7f\x7f\x7f\x7f\x7f\x7f\x7f\x7f\x7f\x7f\x7f\x7f", 16);
  }
  expect_error([&] { read_tracks(corrupt.string()); }, "agents/0");
  // A truncated chunk.
  const auto truncated = copy("truncated.zarr");
  std::filesystem::resize_file(truncated / "frames" / "0", 100);
  expect_error([&] { read_tracks(truncated.string()); }, "frames/0");
  // A big-endian dtype, a missing field, bad JSON.
  const std::string good = catf::test::shared_data("l5kit/single_scene.zarr/agents/.zarray");
  const std::string meta = catf::test::read_text(good);
  std::string big = meta;
  big.replace(big.find("\"<f8\""), 5, "\">f8\"");
  expect_error([&] { catf::dataset::detail::ZarrArray::from_metadata(big, "agents/.zarray", ""); }, "big-endian");
  std::string renamed = meta;
  renamed.replace(renamed.find("\"yaw\""), 5, "\"yew\"");
  const auto missing = copy("missing.zarr");
  catf::test::write_text(missing / "agents" / ".zarray", renamed);
  expect_error([&] { read_tracks(missing.string()); }, "no field 'yaw'");
  catf::test::write_text(missing / "agents" / ".zarray", "{\"zarr_format\": 2, \"shape\": [");
  expect_error([&] { read_tracks(missing.string()); }, "malformed JSON");
  std::filesystem::remove(missing / "agents" / ".zarray");
  expect_error([&] { read_tracks(missing.string(), {TrackFormat::L5kit, false}); }, "no .zarray");
  // A forged shape: refused before it is allocated (it ran out of memory naming no file).
  const auto huge = copy("huge.zarr");
  const std::string scenes = catf::test::read_text(huge / "scenes" / ".zarray");
  const std::string forged =
      std::regex_replace(scenes, std::regex("\"shape\"\\s*:\\s*\\[\\s*[0-9]+\\s*\\]"), "\"shape\": [1000000000000000]");
  ASSERT_NE(forged, scenes);
  catf::test::write_text(huge / "scenes" / ".zarray", forged);
  expect_error([&] { read_tracks(huge.string()); }, "scenes/.zarray: 1000000000000000 records of");
  // Under the 8 GiB bound, a shape its few chunks cannot hold is refused before it is allocated
  // too (it zero-filled gigabytes of fill values first).
  const std::string under =
      std::regex_replace(scenes, std::regex("\"shape\"\\s*:\\s*\\[\\s*[0-9]+\\s*\\]"), "\"shape\": [50000000]");
  catf::test::write_text(huge / "scenes" / ".zarray", under);
  expect_error([&] { read_tracks(huge.string()); }, "its chunks in that range store");
  // Forged chunks (just under the 2 GiB a chunk may hold): the stored chunk's size is checked
  // before the buffer is sized (it zero-filled up to 2 GB first).
  const std::string chunked =
      std::regex_replace(scenes, std::regex("\"chunks\"\\s*:\\s*\\[\\s*[0-9]+\\s*\\]"), "\"chunks\": [10000000]");
  ASSERT_NE(chunked, scenes);
  catf::test::write_text(huge / "scenes" / ".zarray", chunked);
  expect_error([&] { read_tracks(huge.string()); }, "blosc chunk holds");
  std::filesystem::remove_all(dir);
}

// Found by fuzz_zarr: a huge float where an integer belongs was converted to int (undefined
// behaviour, caught by UBSan). Every numeric metadata field must be checked as an integer first.
TEST(L5kit, NonIntegerNumbersInZarrMetadataAreRefused) {
  const auto meta = [](const std::string& format, const std::string& shape, const std::string& chunks,
                       const std::string& field_shape, const std::string& compressor) {
    return "{\"zarr_format\":" + format + ",\"shape\":[" + shape + "],\"chunks\":[" + chunks +
           "],\"dtype\":[[\"xy\",\"<f8\",[" + field_shape + "]]],\"compressor\":" + compressor +
           ",\"fill_value\":null,\"filters\":null,\"order\":\"C\"}";
  };
  const auto open = [](const std::string& text) { return detail::ZarrArray::from_metadata(text, "m/.zarray", ""); };
  EXPECT_EQ(open(meta("2", "10", "5", "2", "null")).length(), 10u);
  expect_error([&] { open(meta("6.66666666666666666666e106", "10", "5", "2", "null")); }, "zarr_format is not 2");
  expect_error([&] { open(meta("2.0", "10", "5", "2", "null")); }, "zarr_format is not 2");
  expect_error([&] { open(meta("\"2\"", "10", "5", "2", "null")); }, "zarr_format is not 2");
  expect_error([&] { open("{\"shape\":[1]}"); }, "zarr_format is not 2");
  expect_error([&] { open(meta("2", "1e300", "5", "2", "null")); }, "shape[0] is not a non-negative integer");
  expect_error([&] { open(meta("2", "10", "-1", "2", "null")); }, "chunks[0] is not a non-negative integer");
  expect_error([&] { open(meta("2", "10", "5", "1.5", "null")); }, "shape is not a non-negative integer");
  expect_error([&] { open(meta("2", "10", "5", "2", "{\"id\":7}")); }, "compressor '?' is not supported");
  expect_error([&] { open(meta("2", "10", "5", "2", "{\"id\":\"zstd\"}")); }, "compressor 'zstd' is not supported");
  expect_error([&] { open("{\"zarr_format\":2,\"shape\":[1],\"chunks\":[1],\"dtype\":[],\"compressor\":null}"); },
               "empty dtype");
}
