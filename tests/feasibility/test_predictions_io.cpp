// Reading and writing predictions (long and l5kit wide CSV), agent positions and ground truth.
#include <gtest/gtest.h>

#include <filesystem>

#include "catf/feasibility/interpret.h"
#include "catf/feasibility/predictions.h"
#include "feasibility_test_support.h"

namespace {

using catf::feasibility::FeasibilityError;
using catf::feasibility::parse_ground_truth;
using catf::feasibility::parse_predictions;
using catf::feasibility::PredictionFormat;
using catf::feasibility::Predictions;
using catf::feasibility::ReadOptions;
using catf::test::expect_error;

const char* kHeader = "scene_id,agent_id,mode,confidence,step,x,y\n";

TEST(LongFormat, GroupsAgentsModesAndStepsWhateverTheRowOrder) {
  const std::string text = std::string(kHeader) +
                           "s1,a3f9_17,1,0.25,2,12,22\n"
                           "s1,a3f9_17,0,0.75,1,1,2\n"
                           "\"s,2\",\"b \"\"x\"\"\",0,1,1,5,6\n"  // quoted ids
                           "s1,a3f9_17,1,0.25,1,11,21\n"
                           "s1,a3f9_17,0,0.75,2,3,4\n"
                           "\n"
                           "\"s,2\",\"b \"\"x\"\"\",0,1,2,7,8\r\n";
  const Predictions p = parse_predictions(text, "pred.csv");
  EXPECT_EQ(p.format, PredictionFormat::Long);
  ASSERT_EQ(p.agents.size(), 2u);
  const auto& a = p.agents[0];
  EXPECT_EQ(a.scene_id, "s1");
  EXPECT_EQ(a.agent_id, "a3f9_17");
  EXPECT_EQ(a.steps, 2u);
  EXPECT_EQ(a.line, 2u);
  ASSERT_EQ(a.hypotheses(), 2u);
  EXPECT_EQ(a.modes, (std::vector<int>{0, 1}));
  EXPECT_EQ(a.confidences, (std::vector<double>{0.75, 0.25}));
  EXPECT_EQ(p.hypothesis(0, 0)[0], (catf::map::Point{1, 2}));
  EXPECT_EQ(p.hypothesis(0, 0)[1], (catf::map::Point{3, 4}));
  EXPECT_EQ(p.hypothesis(0, 1)[0], (catf::map::Point{11, 21}));
  EXPECT_EQ(p.hypothesis(0, 1)[1], (catf::map::Point{12, 22}));
  EXPECT_EQ(p.agents[1].scene_id, "s,2");
  EXPECT_EQ(p.agents[1].agent_id, "b \"x\"");
  EXPECT_EQ(p.hypothesis(1, 0)[1], (catf::map::Point{7, 8}));
  EXPECT_EQ(p.hypothesis_count(), 3u);
  EXPECT_EQ(p.max_steps(), 2u);
}

TEST(LongFormat, ErrorsNameFileLineAndField) {
  struct Case {
    std::string rows;
    std::vector<std::string> needles;
  };
  const std::vector<Case> cases = {
      {"s,a,0,1,1,nan,0\n", {"pred.csv: line 2: field x", "not finite"}},
      {"s,a,0,1,1,0,inf\n", {"pred.csv: line 2: field y", "not finite"}},
      {"s,a,0,1,1,0,1e999\n", {"line 2: field y"}},
      {"s,a,0,1,1,0,abc\n", {"line 2: field y", "'abc' is not a number"}},
      {"s,a,0,-0.5,1,0,0\ns,a,1,1.5,1,0,0\n", {"line 2: field confidence", "negative"}},
      {"s,a,0,0.5,1,0,0\ns,a,1,0.4,1,0,0\n", {"line 2: field confidence", "sum to 0.9", "--renormalize"}},
      {"s,a,0,1,1,0,0\ns,a,0,1,1,0,0\n", {"line 3: field step", "duplicate row", "line 2"}},
      {"s,a,0,1,1,0,0\ns,a,0,1,3,0,0\n", {"line 3: field step", "has no step 2"}},
      {"s,a,0,0.5,1,0,0\ns,a,0,0.5,2,0,0\ns,a,1,0.5,1,0,0\n", {"line 4: field step", "one H per agent"}},
      {"s,a,0,1,1,0,0\ns,a,0,0.9,2,0,0\n", {"line 3: field confidence", "differs", "line 2"}},
      {"s,a,x,1,1,0,0\n", {"line 2: field mode", "not an integer"}},
      {"s,a,0,1,0,0,0\n", {"line 2: field step", "out of range"}},
      {"s,a,0,1,1.5,0,0\n", {"line 2: field step", "not an integer"}},
      {"s,a,0,1,1,0\n", {"line 2", "expected 7 fields"}},
      {"", {"pred.csv: line 1", "no predictions"}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.rows);
    try {
      parse_predictions(std::string(kHeader) + c.rows, "pred.csv");
      ADD_FAILURE() << "accepted";
    } catch (const catf::Error& e) {  // the common CSV reader's errors, and FeasibilityError
      for (const std::string& n : c.needles) EXPECT_NE(std::string(e.what()).find(n), std::string::npos) << e.what();
    }
  }
  expect_error([] { parse_predictions("x,y\n1,2\n", "pred.csv"); }, {"pred.csv: line 1", "header"});
  expect_error([] { parse_predictions("scene_id,agent_id,mode,step,x,y\n", "pred.csv"); },
               {"line 1", "'confidence'"});
  expect_error([] { parse_predictions("", "pred.csv"); }, {"pred.csv: line 1", "empty"});
}

TEST(LongFormat, RenormalizeDividesBySum) {
  ReadOptions options;
  options.renormalize = true;
  const Predictions p = parse_predictions(std::string(kHeader) + "s,a,0,2,1,0,0\ns,a,1,6,1,1,1\n", "p.csv", options);
  EXPECT_DOUBLE_EQ(p.agents[0].confidences[0], 0.25);
  EXPECT_DOUBLE_EQ(p.agents[0].confidences[1], 0.75);
  expect_error([&] { parse_predictions(std::string(kHeader) + "s,a,0,0,1,0,0\n", "p.csv", options); },
               {"line 2", "sum to 0"});
  // Within 1e-6 of 1 is accepted as is.
  const Predictions q = parse_predictions(std::string(kHeader) + "s,a,0,0.5000004,1,0,0\ns,a,1,0.5,1,0,0\n", "q.csv");
  EXPECT_EQ(q.agents[0].confidences[0], 0.5000004);
}

std::string l5kit_header(int modes, int steps) {
  std::string h = "timestamp,track_id";
  for (int k = 0; k < modes; ++k) h += ",conf_" + std::to_string(k);
  for (int k = 0; k < modes; ++k)
    for (int t = 0; t < steps; ++t) h += ",coord_x" + std::to_string(k) + std::to_string(t) + ",coord_y" +
                                         std::to_string(k) + std::to_string(t);
  return h + "\n";
}

TEST(L5kitFormat, OffsetsFromAgentPositionsAndPaddingDropped) {
  // Two agents, 3 modes, 2 steps; the second agent is single-mode, padded as write_pred_csv pads.
  const std::string text = l5kit_header(3, 2) +
                           "1000,7,0.5,0.3,0.2,1,0,2,0,0,1,0,2,-1,0,-2,0\n"
                           "1000,8,1,0,0,0.5,0.5,1,1,0,0,0,0,0,0,0,0\n";
  ReadOptions options;
  options.positions = catf::feasibility::parse_agent_positions(
      "timestamp,track_id,x,y,extra\n1000,7,100,200,z\n1000,8,-5,5,z\n", "agents.csv");
  const Predictions p = parse_predictions(text, "l5.csv", options);
  EXPECT_EQ(p.format, PredictionFormat::L5kit);
  EXPECT_EQ(p.l5kit_modes, 3u);
  ASSERT_EQ(p.agents.size(), 2u);
  EXPECT_EQ(p.agents[0].scene_id, "1000");
  EXPECT_EQ(p.agents[0].agent_id, "7");
  EXPECT_TRUE(p.agents[0].has_origin);
  ASSERT_EQ(p.agents[0].hypotheses(), 3u);
  EXPECT_EQ(p.agents[0].steps, 2u);
  EXPECT_EQ(p.hypothesis(0, 0)[0], (catf::map::Point{101, 200}));
  EXPECT_EQ(p.hypothesis(0, 0)[1], (catf::map::Point{102, 200}));
  EXPECT_EQ(p.hypothesis(0, 1)[1], (catf::map::Point{100, 202}));
  EXPECT_EQ(p.hypothesis(0, 2)[1], (catf::map::Point{98, 200}));
  ASSERT_EQ(p.agents[1].hypotheses(), 1u);  // the two zero padding modes are gone
  EXPECT_EQ(p.hypothesis(1, 0)[1], (catf::map::Point{-4, 6}));

  ReadOptions absolute;
  absolute.absolute = true;
  const Predictions q = parse_predictions(text, "l5.csv", absolute);
  EXPECT_TRUE(q.l5kit_absolute);
  EXPECT_FALSE(q.agents[0].has_origin);
  EXPECT_EQ(q.hypothesis(0, 0)[1], (catf::map::Point{2, 0}));
}

TEST(L5kitFormat, Errors) {
  ReadOptions options;
  options.positions = catf::feasibility::parse_agent_positions("timestamp,track_id,x,y\n1000,7,0,0\n", "agents.csv");
  const std::string h = l5kit_header(2, 1);
  expect_error([&] { parse_predictions(h + "1000,7,0.5,0.5,1,1,2,2\n", "l5.csv", ReadOptions{}); },
               {"l5.csv", "--agents", "--absolute"});
  expect_error([&] { parse_predictions(h + "1000,9,0.5,0.5,1,1,2,2\n", "l5.csv", options); },
               {"l5.csv: line 2: field track_id", "no position", "'9'"});
  expect_error([&] { parse_predictions(h + "1000,7,0.5,0.5,1,1,2,2\n1000,7,0.5,0.5,1,1,2,2\n", "l5.csv", options); },
               {"line 3: field track_id", "duplicate", "line 2"});
  expect_error([&] { parse_predictions(h + "1000,7,0.5,0.5,1,nan,2,2\n", "l5.csv", options); },
               {"line 2: field coord_y00", "not finite"});
  expect_error([&] { parse_predictions(h + "1000,7,0.5,0.75,1,1,2,2\n", "l5.csv", options); },
               {"line 2: field conf_0", "sum to 1.25"});
  expect_error([&] { parse_predictions(h + "1000,7,-0.5,1.5,1,1,2,2\n", "l5.csv", options); },
               {"line 2: field conf_0", "negative"});
  expect_error([&] { parse_predictions("timestamp,track_id,conf_0,coord_x00,coord_y01\n1,2,1,0,0\n", "l5.csv", options); },
               {"line 1", "coord_y00"});
  expect_error([&] { parse_predictions("timestamp,track_id,conf_0,conf_2,coord_x00,coord_y00\n", "l5.csv", options); },
               {"line 1", "conf_"});
  expect_error([] { catf::feasibility::parse_agent_positions("timestamp,track_id,x,y\n1,2,3,4\n1,2,3,4\n", "ag.csv"); },
               {"ag.csv: line 3", "duplicate"});
  expect_error([] { catf::feasibility::parse_agent_positions("t,track_id,x,y\n", "ag.csv"); }, {"ag.csv: line 1"});
}

TEST(Writers, LongRoundTripIsExact) {
  const std::string text = std::string(kHeader) +
                           "s1,a,3,0.1,1,0.1,0.2\ns1,a,3,0.1,2,1e-300,-7.125\n"
                           "s1,a,5,0.9,1,965.78312345678901,988.577\ns1,a,5,0.9,2,1,2\n";
  const Predictions p = parse_predictions(text, "p.csv");
  const std::string again = catf::feasibility::format_predictions(p);
  const Predictions q = parse_predictions(again, "q.csv");
  EXPECT_EQ(q.agents[0].modes, (std::vector<int>{3, 5}));
  EXPECT_EQ(q.agents[0].confidences, p.agents[0].confidences);
  ASSERT_EQ(q.waypoints.size(), p.waypoints.size());
  for (std::size_t i = 0; i < p.waypoints.size(); ++i) EXPECT_EQ(q.waypoints[i], p.waypoints[i]);
  EXPECT_EQ(catf::feasibility::format_predictions(q), again);
}

TEST(Writers, L5kitRoundTripKeepsColumnsAndOffsets) {
  const std::string text = l5kit_header(3, 2) + "1000,7,0.5,0.5,0,1,0,2,0,0,1,0,2,0,0,0,0\n";
  ReadOptions options;
  options.positions = catf::feasibility::parse_agent_positions("timestamp,track_id,x,y\n1000,7,10,20\n", "a.csv");
  const Predictions p = parse_predictions(text, "l5.csv", options);
  ASSERT_EQ(p.agents[0].hypotheses(), 2u);
  const std::string out = catf::feasibility::format_predictions(p);
  EXPECT_EQ(out.substr(0, out.find('\n') + 1), l5kit_header(3, 2));
  EXPECT_EQ(out.substr(out.find('\n') + 1), "1000,7,0.5,0.5,0,1,0,2,0,0,1,0,2,0,0,0,0\n");
  const Predictions q = parse_predictions(out, "q.csv", options);
  EXPECT_EQ(q.waypoints.size(), p.waypoints.size());
}

TEST(Writers, AtomicWriteReplacesAndLeavesNoTemporary) {
  const auto dir = catf::test::temp_dir("feas_atomic");
  const auto path = dir / "out.csv";
  catf::test::write_text(path, "old");
  const Predictions p = parse_predictions(std::string(kHeader) + "s,a,0,1,1,0,0\n", "p.csv");
  catf::feasibility::write_predictions(p, path.string());
  EXPECT_EQ(catf::test::read_text(path), std::string(kHeader) + "s,a,0,1,1,0,0\n");
  std::size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 1u);
  expect_error([&] { catf::feasibility::write_predictions(p, (dir / "missing_dir" / "x.csv").string()); },
               {"missing_dir", "cannot write"});
  std::filesystem::remove_all(dir);
}

TEST(GroundTruth, ReadsAvailabilityAndValidates) {
  const auto gt = parse_ground_truth("scene_id,agent_id,step,x,y,avail\ns,a,2,3,4,0\ns,a,1,1,2,1\ns,b,1,9,9,1\n", "gt.csv");
  EXPECT_TRUE(gt.has_avail);
  ASSERT_EQ(gt.agents.size(), 2u);
  EXPECT_EQ(gt.agents[0].steps, 2u);
  EXPECT_EQ(gt.waypoints[gt.agents[0].offset], (catf::map::Point{1, 2}));
  EXPECT_EQ(gt.avail[gt.agents[0].offset + 1], 0);
  const auto plain = parse_ground_truth("scene_id,agent_id,step,x,y\ns,a,1,1,2\n", "gt.csv");
  EXPECT_FALSE(plain.has_avail);
  EXPECT_EQ(plain.avail, (std::vector<std::uint8_t>{1}));
  expect_error([] { parse_ground_truth("scene_id,agent_id,step,x,y,avail\ns,a,1,1,2,2\n", "gt.csv"); },
               {"gt.csv: line 2: field avail", "not 0 or 1"});
  expect_error([] { parse_ground_truth("scene_id,agent_id,step,x,y\ns,a,1,1,2\ns,a,3,1,2\n", "gt.csv"); },
               {"gt.csv: line 3: field step", "no step 2"});
  expect_error([] { parse_ground_truth("scene_id,agent_id,step,x,y\ns,a,1,1,2\ns,a,1,1,2\n", "gt.csv"); },
               {"line 3: field step", "duplicate"});
  expect_error([] { parse_ground_truth("scene_id,agent_id,step,x,y\ns,a,1,nan,2\n", "gt.csv"); },
               {"line 2: field x"});
  expect_error([] { parse_ground_truth("scene_id,agent_id,x,y\n", "gt.csv"); }, {"line 1", "'step'"});
}

}  // namespace

namespace {

// The benchmark's example submission's layout: case ids as floats, agent_type and
// track_to_predict between the keys and the modalities, four modalities.
const char* kSubmission =
    "case_id,track_id,frame_id,timestamp_ms,agent_type,track_to_predict,x1,y1,x2,y2,x3,y3,x4,y4\n"
    "1.0,7,12,1200,car,1,12,0,22,0,32,0,42,0\n"
    "1.0,7,11,1100,car,1,11,0,21,0,31,0,41,0\n"
    "2.0,9,11,1100,car,1,5,5,6,6,7,7,8,8\n"
    "2.0,9,12,1200,car,1,5,5,6,6,7,7,8,8\n";

}  // namespace

TEST(SubmissionFormat, ReadsRankedModalitiesPerCaseAndTrack) {
  const Predictions p = parse_predictions(kSubmission, "dir/DR_CHN_Merging_ZS0_sub.csv");
  EXPECT_EQ(p.format, PredictionFormat::Interpret);
  EXPECT_TRUE(p.ranked_only);
  ASSERT_EQ(p.agents.size(), 2u);
  EXPECT_EQ(p.agents[0].scene_id, "DR_CHN_Merging_ZS0_case1");  // the scenario, "1.0" as case 1
  EXPECT_EQ(p.agents[0].agent_id, "7");
  EXPECT_EQ(p.agents[0].steps, 2u);
  ASSERT_EQ(p.agents[0].hypotheses(), 4u);
  // Rank confidences (M - i) / (M (M + 1) / 2): 0.4, 0.3, 0.2, 0.1.
  EXPECT_NEAR(p.agents[0].confidences[0], 0.4, 1e-12);
  EXPECT_NEAR(p.agents[0].confidences[3], 0.1, 1e-12);
  // Rows out of order are put in frame order: modality 2 of track 7 at frames 11 and 12.
  EXPECT_EQ(p.hypothesis(0, 1)[0].x, 21);
  EXPECT_EQ(p.hypothesis(0, 1)[1].x, 22);
  // Written back and read again: the same agents, hypotheses and waypoints.
  const Predictions again = parse_predictions(catf::feasibility::format_predictions(p), "DR_CHN_Merging_ZS0_sub.csv");
  ASSERT_EQ(again.agents.size(), 2u);
  EXPECT_EQ(again.waypoints, p.waypoints);
  EXPECT_EQ(again.agents[1].scene_id, "DR_CHN_Merging_ZS0_case2");
}

TEST(SubmissionFormat, WritesTheMostConfidentFirstAndRefusesWhatItCannotSay) {
  Predictions p = parse_predictions(kSubmission, "X_sub.csv");
  std::swap(p.agents[0].confidences[0], p.agents[0].confidences[3]);  // modality 4 now the most confident
  const std::string text = catf::feasibility::format_predictions(p);
  EXPECT_NE(text.find("case_id,track_id,frame_id,timestamp_ms,agent_type,track_to_predict,x1,y1,x2,y2,x3,y3,x4,y4\n"),
            std::string::npos);
  EXPECT_NE(text.find("\n1,7,11,1100,car,1,41,0,"), std::string::npos) << text;
  // Frames must run without gaps.
  expect_error(
      [] {
        parse_predictions("case_id,track_id,frame_id,timestamp_ms,x1,y1\n1,7,11,1100,0,0\n1,7,13,1300,0,0\n", "g_sub.csv");
      },
      {"g_sub.csv", "case 1 track 7", "jumps from frame 11 to 13"});
  // Only case scenes can be written as a submission.
  Predictions other = parse_predictions(std::string(kHeader) + "s1,a,0,1,1,0,0\n", "pred.csv");
  other.format = PredictionFormat::Interpret;
  expect_error<FeasibilityError>([&] { catf::feasibility::format_predictions(other); }, {"'s1' is not a benchmark case"});
}

TEST(SubmissionFormat, TheBenchmarksMissIsLateralOneMetreAndLongitudinalBySpeed) {
  using catf::feasibility::benchmark_longitudinal_threshold;
  using catf::feasibility::benchmark_miss;
  EXPECT_EQ(benchmark_longitudinal_threshold(0.5), 1.0);
  EXPECT_NEAR(benchmark_longitudinal_threshold(6.2), 1.5, 1e-12);
  EXPECT_EQ(benchmark_longitudinal_threshold(20.0), 2.0);
  // Truth heading north (yaw pi/2) at 20 m/s: 1.9 m ahead is within, 1.1 m to the side is not.
  const double north = M_PI / 2;
  EXPECT_FALSE(benchmark_miss({0.0, 1.9}, {0.0, 0.0}, north, 20.0));
  EXPECT_TRUE(benchmark_miss({1.1, 0.0}, {0.0, 0.0}, north, 20.0));
  EXPECT_TRUE(benchmark_miss({0.0, 1.9}, {0.0, 0.0}, north, 1.0));  // slow: 1 m along too
  EXPECT_FALSE(benchmark_miss({0.9, -0.9}, {0.0, 0.0}, north, 1.0));
}
