// Eight threads sharing one Predictor (the default model) and one GridIndex: every forecast the
// same as one thread's, to the bit (Predictor::predict serialises its calls; the index is read-only).
#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

#include "catf/map/grid_index.h"
#include "catf/predictor/predictor.h"
#include "predictor/predictor_test_support.h"
#include "test_support.h"

namespace cp = catf::predictor;

TEST(PredictorConcurrency, EightThreadsSharingOnePredictorAndIndexGetTheSameForecasts) {
  const cp::Predictor model = cp::Predictor::load_default();
  const catf::map::DrivableMap map = catf::test::road_map();
  const catf::map::GridIndex index = catf::map::GridIndex::build(map);
  const cp::Features f = catf::test::arc_features(model.feature_spec(), 24, 7);
  const std::vector<cp::AgentForecast> reference = model.predict(f);
  std::vector<std::uint8_t> on_road(reference.size());
  for (std::size_t i = 0; i < reference.size(); ++i) on_road[i] = index.drivable(reference[i].xy.back().x, reference[i].xy.back().y);
  std::atomic<std::size_t> mismatches{0}, forecasts{0};
  std::vector<std::thread> pool;
  for (int t = 0; t < 8; ++t)
    pool.emplace_back([&] {
      for (int round = 0; round < 4; ++round) {
        const std::vector<cp::AgentForecast> got = model.predict(f);
        for (std::size_t i = 0; i < got.size(); ++i) {
          mismatches += got[i].xy.size() != reference[i].xy.size() || got[i].confidences != reference[i].confidences;
          for (std::size_t k = 0; k < got[i].xy.size() && k < reference[i].xy.size(); ++k)
            mismatches += got[i].xy[k].x != reference[i].xy[k].x || got[i].xy[k].y != reference[i].xy[k].y;
          mismatches += static_cast<std::uint8_t>(index.drivable(got[i].xy.back().x, got[i].xy.back().y)) != on_road[i];
        }
        forecasts += got.size();
      }
    });
  for (std::thread& th : pool) th.join();
  EXPECT_EQ(mismatches.load(), 0u) << "of " << forecasts.load() << " forecasts";
  EXPECT_EQ(forecasts.load(), 8u * 4u * reference.size());
}
