// catf eval and catf demo with the bundled default model, as a user runs them.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <vector>
#include <filesystem>

#include "test_support.h"

namespace {

using catf::test::json_value;

TEST(CliEval, DefaultModelBeatsConstantVelocityAndTheFilterHelps) {
  // A few hundred test samples of the default model's town: fast, and enough to compare.
  const std::string data = "--split test --max-samples 300 --json";
  const catf::test::CliRun cv = catf::test::run_catf("eval --model cv " + data);
  ASSERT_EQ(cv.status, 0) << cv.err;
  const catf::test::CliRun model = catf::test::run_catf("eval " + data);
  ASSERT_EQ(model.status, 0) << model.err;
  const catf::test::CliRun filtered = catf::test::run_catf("eval --filter " + data);
  ASSERT_EQ(filtered.status, 0) << filtered.err;
  for (const char* key : {"samples", "minADE_1", "minADE_3", "minADE_6", "minFDE_1", "minFDE_3", "minFDE_6",
                          "offroad_rate_3", "nll"})
    EXPECT_FALSE(std::isnan(json_value(model.out, key))) << key << " missing in " << model.out;
  EXPECT_EQ(json_value(model.out, "samples"), 300);
  EXPECT_LT(json_value(model.out, "minADE_6"), 0.5 * json_value(cv.out, "minADE_6")) << model.out << "\n" << cv.out;
  EXPECT_LT(json_value(model.out, "offroad_rate_3"), json_value(cv.out, "offroad_rate_3"));
  EXPECT_LE(json_value(filtered.out, "offroad_rate_3"), json_value(model.out, "offroad_rate_3"));
  // CV has one hypothesis: its minADE does not depend on K.
  EXPECT_DOUBLE_EQ(json_value(cv.out, "minADE_1"), json_value(cv.out, "minADE_6"));
  // Constant velocity continues each car's state at t: no kinematic limit is broken; the model's
  // hypotheses almost never break one either.
  EXPECT_EQ(json_value(cv.out, "kinematic_rate_1"), 0.0) << cv.out;
  for (const char* key : {"kinematic_rate_1", "kinematic_rate_3", "kinematic_rate_6"})
    EXPECT_LE(json_value(model.out, key), 0.05) << key << " in " << model.out;
  // --gaps takes the samples with missing frames too (the town's tracks have none, but the agents
  // that appear in the last second now count); the groups include the moving cars off the map.
  const catf::test::CliRun gaps = catf::test::run_catf("eval --gaps --split test --max-samples 50 --json");
  ASSERT_EQ(gaps.status, 0) << gaps.err;
  EXPECT_EQ(json_value(gaps.out, "samples"), 50);
  EXPECT_FALSE(std::isnan(json_value(gaps.out, "moving_off_map_samples"))) << gaps.out;
}

TEST(CliEval, KinematicAndCollisionRatesAreCatfFeasibilitys) {
  // eval reads each sample's recording again: its rates are catf feasibility's on the same
  // predictions with the same tracks, and the filter lowers the collisions (weight 1).
  const std::filesystem::path dir = catf::test::temp_dir("eval_collisions");
  const std::string map = (dir / "town" / "map.geojson").string(), tracks = (dir / "town" / "tracks.csv").string();
  const std::string pred = (dir / "pred.csv").string();
  ASSERT_EQ(catf::test::run_catf("generate --seed 3 --duration 90 --out " + (dir / "town").string()).status, 0);
  const std::string data = "--map " + map + " --tracks " + tracks + " --split all --max-samples 400 --no-cache --json";
  const catf::test::CliRun eval = catf::test::run_catf("eval " + data + " --pred-out " + pred);
  ASSERT_EQ(eval.status, 0) << eval.err;
  const catf::test::CliRun check = catf::test::run_catf("feasibility --map " + map + " --pred " + pred + " --tracks " + tracks + " --json");
  ASSERT_EQ(check.status, 0) << check.err;
  for (const char* key : {"kinematic_rate_1", "kinematic_rate_3", "collision_rate_1", "collision_rate_3", "collision_rate_6"})
    EXPECT_DOUBLE_EQ(json_value(eval.out, key), json_value(check.out, key)) << key << "\n" << eval.out << "\n" << check.out;
  EXPECT_GT(json_value(eval.out, "collision_rate_3"), 0.0) << eval.out;  // parked cars in the town's streets
  const catf::test::CliRun filtered = catf::test::run_catf("eval --filter " + data);
  ASSERT_EQ(filtered.status, 0) << filtered.err;
  EXPECT_LT(json_value(filtered.out, "collision_rate_3"), json_value(eval.out, "collision_rate_3")) << filtered.out;
  std::filesystem::remove_all(dir);
}

TEST(CliEval, ConfidenceAdaptMovesOnlyTheConfidences) {
  // Through a recording the most confident hypothesis's confidence is recalibrated from the
  // outcomes already seen (ModelConfig::confidence_adapt); the hypotheses and their ranking stay.
  const std::filesystem::path dir = catf::test::temp_dir("eval_adapt");
  ASSERT_EQ(catf::test::run_catf("generate --seed 4 --duration 25 --vehicles 10 --out " + (dir / "town").string()).status, 0);
  const std::string data = "eval --map " + (dir / "town" / "map.geojson").string() + " --tracks " +
                           (dir / "town" / "tracks.csv").string() + " --split all --no-cache --json --threads 1";
  const catf::test::CliRun off = catf::test::run_catf(data + " --confidence-adapt 0");
  const catf::test::CliRun on = catf::test::run_catf(data + " --confidence-adapt 1");
  ASSERT_EQ(off.status, 0) << off.err;
  ASSERT_EQ(on.status, 0) << on.err;
  EXPECT_EQ(json_value(off.out, "confidence_adapt"), 0.0);
  EXPECT_EQ(json_value(on.out, "confidence_adapt"), 1.0);
  for (const char* key : {"samples", "minADE_1", "minADE_3", "minFDE_1", "offroad_rate_3", "parked_stay_rate"})
    EXPECT_DOUBLE_EQ(json_value(on.out, key), json_value(off.out, key)) << key;
  EXPECT_NE(json_value(on.out, "confidence_ece"), json_value(off.out, "confidence_ece"));
  const catf::test::CliRun bad = catf::test::run_catf(data + " --confidence-adapt -1");
  EXPECT_EQ(bad.status, 2) << bad.err;
  EXPECT_NE(bad.err.find("--confidence-adapt"), std::string::npos) << bad.err;
  std::filesystem::remove_all(dir);
}

TEST(CliCalibrate, MeasuresRankConfidencesAndTheCalibratedModelEvaluates) {
  const std::filesystem::path dir = catf::test::temp_dir("calibrate");
  const std::string out = (dir / "calibrated.catf").string();
  const catf::test::CliRun run = catf::test::run_catf("calibrate --split val --max-samples 300 --json --out " + out);
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_EQ(json_value(run.out, "samples"), 300);
  // Six confidences, non-increasing, summing to 1.
  const std::size_t at = run.out.find("\"rank_confidences\":[");
  ASSERT_NE(at, std::string::npos) << run.out;
  std::vector<double> q;
  for (const char* p = run.out.c_str() + at + 20; *p && *p != ']';) {
    char* end = nullptr;
    q.push_back(std::strtod(p, &end));
    p = *end == ',' ? end + 1 : end;
  }
  ASSERT_EQ(q.size(), 6u) << run.out;
  double sum = 0.0;
  for (std::size_t t = 0; t < q.size(); ++t) {
    sum += q[t];
    if (t) EXPECT_LE(q[t], q[t - 1]);
  }
  EXPECT_NEAR(sum, 1.0, 1e-9);
  const catf::test::CliRun eval = catf::test::run_catf("eval --split test --max-samples 100 --json --model " + out);
  ASSERT_EQ(eval.status, 0) << eval.err;
  EXPECT_LT(json_value(eval.out, "minADE_6"), json_value(eval.out, "minADE_1"));
  // What cannot be calibrated, and usage errors.
  const catf::test::CliRun town = catf::test::run_catf("calibrate --model catf_town_cpu --max-samples 50 --out " + out);
  EXPECT_EQ(town.status, 1);
  EXPECT_NE(town.err.find("queries decoder"), std::string::npos) << town.err;
  EXPECT_EQ(catf::test::run_catf("calibrate --split val").status, 2);  // no --out
  EXPECT_EQ(catf::test::run_catf("calibrate --model cv --out " + out).status, 2);
  // --set changes how outputs are chosen (here: moving agents uncapped), nothing else.
  const catf::test::CliRun set = catf::test::run_catf("calibrate --split val --max-samples 100 --set coverage_cap_moving=0 --out " + out);
  ASSERT_EQ(set.status, 0) << set.err;
  const catf::test::CliRun info = catf::test::run_catf("model-info --json " + out);
  ASSERT_EQ(info.status, 0) << info.err;
  EXPECT_NE(info.out.find("\"coverage_cap_moving\":0"), std::string::npos) << info.out;
  const catf::test::CliRun arch = catf::test::run_catf("calibrate --max-samples 50 --set d_model=32 --out " + out);
  EXPECT_EQ(arch.status, 2);
  EXPECT_NE(arch.err.find("not 'd_model=32'"), std::string::npos) << arch.err;
  EXPECT_EQ(catf::test::run_catf("calibrate --max-samples 50 --set coverage_cap_moving=-3 --out " + out).status, 2);
  // A refused --set is a usage error even for a model that could not be calibrated anyway.
  EXPECT_EQ(catf::test::run_catf("calibrate --model catf_town_cpu --set d_model=32 --out " + out).status, 2);
  std::filesystem::remove_all(dir);
}

TEST(CliEnsemble, JoinsModelsThatThenEvaluateAndRefusesTraining) {
  const std::filesystem::path dir = catf::test::temp_dir("ensemble_cli");
  const std::string out = (dir / "ens.catf").string();
  const catf::test::CliRun run = catf::test::run_catf("ensemble catf_cpu catf_cpu --json --out " + out);
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.out.find("\"members\":["), std::string::npos) << run.out;
  const catf::test::CliRun info = catf::test::run_catf("model-info --json " + out);
  ASSERT_EQ(info.status, 0) << info.err;
  EXPECT_NE(info.out.find("\"ensemble\":2"), std::string::npos) << info.out;
  // The default model twice chooses what it chooses alone.
  const catf::test::CliRun one = catf::test::run_catf("eval --split test --max-samples 60 --json");
  const catf::test::CliRun two = catf::test::run_catf("eval --split test --max-samples 60 --json --model " + out);
  ASSERT_EQ(two.status, 0) << two.err;
  EXPECT_NEAR(json_value(two.out, "minADE_1"), json_value(one.out, "minADE_1"), 1e-3);
  // An ensemble is joined, not trained; usage errors.
  const catf::test::CliRun train =
      catf::test::run_catf("train --epochs 1 --max-samples 64 --init " + out + " --out " + (dir / "t.catf").string());
  EXPECT_EQ(train.status, 1);
  EXPECT_NE(train.err.find("not trained as one"), std::string::npos) << train.err;
  EXPECT_EQ(catf::test::run_catf("ensemble catf_cpu --out " + out).status, 2);
  EXPECT_EQ(catf::test::run_catf("ensemble catf_cpu catf_cpu").status, 2);
  const catf::test::CliRun town = catf::test::run_catf("ensemble catf_cpu catf_town_cpu --out " + out);
  EXPECT_EQ(town.status, 1);
  EXPECT_NE(town.err.find("catf_town_cpu"), std::string::npos) << town.err;
  std::filesystem::remove_all(dir);
}

TEST(CliEval, BadArgumentsAreUsageErrors) {
  EXPECT_EQ(catf::test::run_catf("eval --split sideways").status, 2);
  EXPECT_EQ(catf::test::run_catf("eval --hard").status, 2);  // --hard needs --filter
  EXPECT_EQ(catf::test::run_catf("eval --map x.osm").status, 2);  // --map without --tracks
  EXPECT_EQ(catf::test::run_catf("eval --filter --keep 0").status, 2);  // as catf filter --keep 0
  // Before libgomp would try to start them (it spun for minutes, or failed to allocate).
  for (const char* threads : {"-1", "100000"}) {
    const catf::test::CliRun r = catf::test::run_catf(std::string("eval --threads ") + threads);
    EXPECT_EQ(r.status, 2) << threads;
    EXPECT_NE(r.err.find("--threads must be 0 (auto) to 256"), std::string::npos) << r.err;
  }
  const catf::test::CliRun missing = catf::test::run_catf("eval --model /nonexistent.catf");
  EXPECT_EQ(missing.status, 1);
  EXPECT_NE(missing.err.find("/nonexistent.catf"), std::string::npos) << missing.err;
}

TEST(CliDemo, PredictsFiltersAndWritesPngs) {
  const auto dir = catf::test::temp_dir("demo");
  const catf::test::CliRun run = catf::test::run_catf("demo --out " + (dir / "out").string() + " --pngs 2");
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.out.find("constant velocity"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("model + feasibility filter"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("before the filter"), std::string::npos) << run.out;
  std::size_t pngs = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir / "out")) pngs += e.path().extension() == ".png";
  EXPECT_EQ(pngs, 2u);
  // Bad values are refused before any work, and nothing is created.
  EXPECT_EQ(catf::test::run_catf("demo --size 10 --out " + (dir / "small").string()).status, 2);
  EXPECT_FALSE(std::filesystem::exists(dir / "small"));
  EXPECT_EQ(catf::test::run_catf("demo --town-seed -1 --out " + (dir / "negative").string()).status, 2);
  std::filesystem::remove_all(dir);
}

}  // namespace
