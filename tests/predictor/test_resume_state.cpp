// The resume file's training state: written as JSON, read back from it and from the key=value
// text that the files of interrupted runs of older versions hold.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include <nlohmann/json.hpp>

#include "catf/predictor/error.h"
#include "resume_state.h"

namespace catf::predictor {
namespace {

using internal::parse_state;
using internal::RunState;
using internal::state_json;

// What catf wrote before the JSON (a state of one epoch, as in a .resume file of then).
const char* const kOldState =
    "epochs_done=1\nstep=10\nbest_epoch=1\nbest_score=3.8634119241257383\nelapsed=0.80034809\nseed=7\n"
    "batch=64\nlearning_rate=0.001\nwarmup_epochs=5\n"
    "record epoch=1 loss=907.008203125 nll=905.3816772460938 offroad=0.3787382528185844 lr=4.545454545454546e-05 "
    "sps=1075.0866286747291 seconds=0.595300865 val_samples=236 val_nll=885.9638850336491 "
    "val_exact=1079983652305638.1 val_count=2.707627118644068 ks=1,3,6 "
    "ade=3.868410752646194,3.86779100247848,3.8634119241257383 fde=10.60108028273215,10.588562570816583,10.56105110881568 "
    "rate=0.054152542372881356,0.05409604519774011,0.054152542372881356\n";

void expect_old_state(const RunState& s, std::uint64_t seed) {
  EXPECT_EQ(s.epochs_done, 1);
  EXPECT_EQ(s.step, 10);
  EXPECT_EQ(s.best_epoch, 1);
  EXPECT_EQ(s.best_score, 3.8634119241257383);
  EXPECT_EQ(s.elapsed, 0.80034809);
  EXPECT_EQ(seed, 7u);
  EXPECT_EQ(s.batch, 64);
  EXPECT_EQ(s.learning_rate, 0.001);
  EXPECT_EQ(s.warmup_epochs, 5);
  ASSERT_EQ(s.history.size(), 1u);
  const EpochRecord& r = s.history[0];
  EXPECT_EQ(r.epoch, 1);
  EXPECT_EQ(r.train_loss, 907.008203125);
  EXPECT_EQ(r.train_nll, 905.3816772460938);
  EXPECT_EQ(r.train_offroad, 0.3787382528185844);
  EXPECT_EQ(r.learning_rate, 4.545454545454546e-05);
  EXPECT_EQ(r.samples_per_s, 1075.0866286747291);
  EXPECT_EQ(r.seconds, 0.595300865);
  EXPECT_EQ(r.val.samples, 236u);
  EXPECT_EQ(r.val.nll, 885.9638850336491);
  EXPECT_EQ(r.val.offroad_exact, 1079983652305638.1);
  EXPECT_EQ(r.val.offroad_count, 2.707627118644068);
  EXPECT_EQ(r.val.ks, (std::vector<std::size_t>{1, 3, 6}));
  EXPECT_EQ(r.val.min_ade, (std::vector<double>{3.868410752646194, 3.86779100247848, 3.8634119241257383}));
  EXPECT_EQ(r.val.min_fde, (std::vector<double>{10.60108028273215, 10.588562570816583, 10.56105110881568}));
  EXPECT_EQ(r.val.offroad_rate, (std::vector<double>{0.054152542372881356, 0.05409604519774011, 0.054152542372881356}));
}

TEST(ResumeState, TheOldKeyValueTextStillReads) {
  std::uint64_t seed = 0;
  const RunState s = parse_state(kOldState, "old.catf.resume", &seed);
  expect_old_state(s, seed);
}

TEST(ResumeState, WrittenAsJsonAndReadBackTheSame) {
  std::uint64_t seed = 0;
  const RunState old = parse_state(kOldState, "old.catf.resume", &seed);
  const std::string text = state_json(old, seed);
  const nlohmann::ordered_json j = nlohmann::ordered_json::parse(text);  // JSON, keys in their order
  EXPECT_EQ(j.begin().key(), "epochs_done");
  EXPECT_EQ(j["records"].size(), 1u);
  EXPECT_EQ(j["records"][0]["ks"], nlohmann::ordered_json::parse("[1,3,6]"));
  std::uint64_t again = 0;
  const RunState back = parse_state(text, "new.catf.resume", &again);
  expect_old_state(back, again);
  EXPECT_EQ(state_json(parse_state(text, "new.catf.resume", nullptr), seed), text);
}

TEST(ResumeState, NotFiniteIsNullAndReadsBack) {
  RunState s;  // best_score +inf: no epoch was best yet
  s.warmup_epochs = 1;
  EpochRecord r;
  r.epoch = 1;
  r.train_loss = std::numeric_limits<double>::quiet_NaN();  // a diverged epoch
  r.val.ks = {1};
  r.val.min_ade = {std::numeric_limits<double>::infinity()};
  r.val.min_fde = r.val.offroad_rate = {0.5};
  s.history.push_back(r);
  const std::string text = state_json(s, 1);
  EXPECT_NE(text.find("\"best_score\":null"), std::string::npos) << text;
  EXPECT_NE(text.find("\"loss\":null"), std::string::npos) << text;
  const RunState back = parse_state(text, "x.resume", nullptr);
  EXPECT_TRUE(std::isinf(back.best_score) && back.best_score > 0);
  ASSERT_EQ(back.history.size(), 1u);
  EXPECT_TRUE(std::isnan(back.history[0].train_loss));
  EXPECT_TRUE(std::isnan(back.history[0].val.min_ade[0]));
  EXPECT_EQ(back.history[0].val.min_fde[0], 0.5);
}

TEST(ResumeState, ADamagedValueIsRefusedByItsKey) {
  for (const std::string& text : {std::string("epochs_done=x\nstep=1\n"), std::string(R"({"epochs_done":"x","step":1})")}) {
    try {
      parse_state(text, "bad.resume", nullptr);
      ADD_FAILURE() << "accepted " << text;
    } catch (const PredictorError& e) {
      EXPECT_NE(std::string(e.what()).find("bad.resume: the training state's 'epochs_done'"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(parse_state(R"({"epochs_done":1,)", "cut.resume", nullptr), PredictorError);
  EXPECT_THROW(parse_state(R"({"records":[1]})", "odd.resume", nullptr), PredictorError);
}

TEST(ResumeState, TextThatIsNoStateIsRefused) {
  for (const std::string& text : {std::string(""), std::string("{}")}) {  // a best-model file's empty state
    try {
      parse_state(text, "model.catf", nullptr);
      ADD_FAILURE() << "accepted '" << text << "'";
    } catch (const PredictorError& e) {
      EXPECT_NE(std::string(e.what()).find("not a resume file"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace catf::predictor
