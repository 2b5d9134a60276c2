// Predictor::untrained: seeded, and libtorch's global generator left as it was.
#include <gtest/gtest.h>

#include <torch/torch.h>

#include <vector>

#include "catf/predictor/predictor.h"
#include "predictor/predictor_test_support.h"
#include "test_support.h"

namespace cp = catf::predictor;

// Predictor::untrained seeds its own initialisation and hands libtorch's global generator back
// as it found it (it once deadlocked on the generator's lock).
TEST(PredictorNetworks, UntrainedIsSeededAndLeavesTheGlobalGeneratorAlone) {
  const cp::ModelConfig c = catf::test::tiny_config(cp::ModelKind::Catf);
  const cp::Features f = catf::test::arc_features(cp::FeatureSpec::of(c, false), 6, 5);
  const auto predict = [&](const cp::Predictor& p) {
    std::vector<float> xy, conf;
    p.predict_agent_frame(f, xy, conf, 4);
    return xy;
  };
  torch::manual_seed(5);
  const float expected = torch::rand({1}).item<float>();
  torch::manual_seed(5);
  const cp::Predictor a = cp::Predictor::untrained(c, 3);
  EXPECT_EQ(torch::rand({1}).item<float>(), expected);
  const cp::Predictor b = cp::Predictor::untrained(c, 3);
  const cp::Predictor other = cp::Predictor::untrained(c, 4);
  EXPECT_EQ(predict(a), predict(b));
  EXPECT_NE(predict(a), predict(other));
  // Rasters drawn with the other colours beyond the map are refused, not predicted from.
  cp::FeatureSpec unmapped = cp::FeatureSpec::of(c, false);
  unmapped.unknown_outside_map = true;
  const cp::Features g = catf::test::arc_features(unmapped, 6, 5);
  catf::test::expect_error<cp::PredictorError>([&] { a.predict(g); }, {"unmapped colour"});
}
