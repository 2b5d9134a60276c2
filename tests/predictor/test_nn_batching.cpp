// Batching and its training augmentations (nn/batch_builder.h): short histories, cropped maps.
#include <gtest/gtest.h>

#include <numeric>

#include "catf/predictor/config.h"
#include "nn/batch_builder.h"
#include "predictor/nn_test_support.h"
#include "predictor/predictor_test_support.h"

namespace cp = catf::predictor;
namespace ci = catf::predictor::internal;
using torch::Tensor;
using catf::test::make_batch;
using catf::test::max_abs_diff;

TEST(PredictorNetworks, CutHistoriesBlankTheOldestStatesOnly) {
  cp::ModelConfig c = catf::test::tiny_config(cp::ModelKind::Tf);  // history 4: 5 states
  const cp::Features f = catf::test::arc_features(cp::FeatureSpec::of(c, true), 64, 2);
  ci::BatchBuilder builder;
  std::vector<std::size_t> rows(64);
  std::iota(rows.begin(), rows.end(), std::size_t{0});
  const ci::Batch b = builder.build(f, rows.data(), 64, true);
  const Tensor before = b.history.clone();
  builder.cut_histories(0.5, 7, 64);
  int cut = 0;
  for (std::int64_t i = 0; i < 64; ++i) {
    const Tensor observed = b.history[i].select(1, 6);  // the observed flags, oldest first
    const std::int64_t blank = (observed == 0).sum().item<std::int64_t>();
    EXPECT_LT(blank, 5) << "row " << i << ": the present state is never cut";
    if (blank == 0) {
      EXPECT_EQ(max_abs_diff(b.history[i], before[i]), 0.0);
      continue;
    }
    ++cut;
    EXPECT_EQ(b.history[i].narrow(0, 0, blank).abs().sum().item<double>(), 0.0);     // the oldest ones, zeros
    EXPECT_EQ(max_abs_diff(b.history[i].narrow(0, blank, 5 - blank), before[i].narrow(0, blank, 5 - blank)), 0.0);
  }
  EXPECT_GT(cut, 16);  // about half of 64
  EXPECT_LT(cut, 48);
  // The same seed cuts the same rows.
  const Tensor once = b.history.clone();
  builder.build(f, rows.data(), 64, true);
  builder.cut_histories(0.5, 7, 64);
  EXPECT_EQ(max_abs_diff(b.history, once), 0.0);
}

// Map crops paint everything outside a rectangle around the agent as beyond the map, in about
// the asked share of rows, the same for the same seed, leaving agents' boxes alone.
TEST(PredictorNetworks, CropMapsPaintTheOutsideOfARectangleButNotAgents) {
  const cp::ModelConfig c = catf::test::tiny_config(cp::ModelKind::Catf);  // a 32 x 32 raster
  cp::Features f = catf::test::arc_features(cp::FeatureSpec::of(c, true), 64, 3);
  const int S = c.raster_size;
  const auto set = [&](std::size_t row, int u, int v, catf::dataset::Rgb col) {
    std::uint8_t* px = f.raster.data() + row * f.raster_bytes() + 3 * static_cast<std::size_t>(v * S + u);
    px[0] = col.r, px[1] = col.g, px[2] = col.b;
  };
  for (std::size_t i = 0; i < f.count; ++i) {
    for (int v = 0; v < S; ++v)
      for (int u = 0; u < S; ++u) set(i, u, v, {70, 70, 70});  // the road's grey everywhere
    set(i, 8, 16, {0, 230, 0});                                   // the agent
    set(i, 31, 0, {40, 120, 255});                                // another car, far ahead and left
  }
  ci::BatchBuilder builder;
  const ci::Batch b = make_batch(f, builder, 64);
  const Tensor before = b.raster.clone();
  builder.crop_maps(0.0, 7, 64, c.raster_resolution);
  EXPECT_EQ(max_abs_diff(b.raster, before), 0.0);
  builder.crop_maps(0.5, 7, 64, c.raster_resolution);
  const Tensor purple = torch::tensor({80.0f, 0.0f, 80.0f}).div(255.0f).view({3, 1});
  int cropped = 0;
  for (std::int64_t i = 0; i < 64; ++i) {
    const Tensor now = b.raster[i].reshape({3, -1}), was = before[i].reshape({3, -1});
    const Tensor changed = (now - was).abs().sum(0) > 0;  // (S*S)
    const std::int64_t n = changed.sum().item<std::int64_t>();
    if (n == 0) continue;
    ++cropped;
    // Every changed pixel is now the unmapped colour; the two agents' pixels are unchanged.
    EXPECT_LT((now.index({torch::indexing::Slice(), changed}) - purple).abs().max().item<float>(), 1e-6f);
    EXPECT_FALSE(changed[16 * S + 8].item<bool>());
    EXPECT_FALSE(changed[0 * S + 31].item<bool>());
  }
  EXPECT_GT(cropped, 16);
  EXPECT_LT(cropped, 48);
  const Tensor once = b.raster.clone();
  make_batch(f, builder, 64);
  builder.crop_maps(0.5, 7, 64, c.raster_resolution);
  EXPECT_EQ(max_abs_diff(b.raster, once), 0.0);
  // The option needs the unmapped colour.
  cp::ModelConfig bad = c;
  bad.map_crop = 0.3;
  EXPECT_THROW(cp::validate(bad), cp::PredictorError);
  bad.unknown_outside_map = true;
  EXPECT_NO_THROW(cp::validate(bad));
}
