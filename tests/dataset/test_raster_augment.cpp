// crop_raster_to_rectangle (catf/dataset/raster_augment.h): the outside of a rectangle around the
// agent painted, the agents' pixels and the inside left as they were.
#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <vector>

#include "catf/common/random.h"
#include "catf/dataset/raster_augment.h"

using catf::dataset::Rgb;

namespace {

constexpr int kSize = 64;  // 64 m at 1 m a pixel: the agent at (16, 32)
const Rgb kFill{80, 0, 80};

// R, G and B planes of the road's grey, the target at its place and another car ahead and left.
std::vector<float> road_planes() {
  std::vector<float> p(3 * kSize * kSize);
  const auto set = [&](int u, int v, Rgb c) {
    const std::size_t k = static_cast<std::size_t>(v * kSize + u), plane = kSize * kSize;
    p[k] = c.r / 255.0f, p[plane + k] = c.g / 255.0f, p[2 * plane + k] = c.b / 255.0f;
  };
  for (int v = 0; v < kSize; ++v)
    for (int u = 0; u < kSize; ++u) set(u, v, {70, 70, 70});
  set(kSize / 4, kSize / 2, {0, 230, 0});  // the target
  set(kSize - 1, 0, {40, 120, 255});       // another car
  return p;
}

bool same_pixel(const std::vector<float>& a, const std::vector<float>& b, int u, int v) {
  const std::size_t k = static_cast<std::size_t>(v * kSize + u), plane = kSize * kSize;
  return a[k] == b[k] && a[plane + k] == b[plane + k] && a[2 * plane + k] == b[2 * plane + k];
}

bool fill_pixel(const std::vector<float>& a, int u, int v) {
  const std::size_t k = static_cast<std::size_t>(v * kSize + u), plane = kSize * kSize;
  return a[k] == kFill.r / 255.0f && a[plane + k] == kFill.g / 255.0f && a[2 * plane + k] == kFill.b / 255.0f;
}

}  // namespace

TEST(RasterAugment, CropPaintsTheOutsideOfARectangleAndKeepsAgentsAndTheInside) {
  int painted = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const std::vector<float> before = road_planes();
    std::vector<float> p = before;
    std::uint64_t state = seed, five = seed;
    catf::dataset::crop_raster_to_rectangle(p.data(), kSize, 1.0, kFill, state);
    for (int k = 0; k < 5; ++k) catf::splitmix64(five);
    EXPECT_EQ(state, five);  // the rectangle takes five draws of the stream
    // The agents are kept; every other pixel is either as it was (inside) or the fill (outside).
    EXPECT_TRUE(same_pixel(p, before, kSize / 4, kSize / 2));
    EXPECT_TRUE(same_pixel(p, before, kSize - 1, 0));
    int inside = 0;
    for (int v = 0; v < kSize; ++v)
      for (int u = 0; u < kSize; ++u) {
        const bool kept = same_pixel(p, before, u, v);
        ASSERT_TRUE(kept || fill_pixel(p, u, v)) << u << ", " << v;
        inside += kept;
        painted += !kept;
      }
    // The inside is a rectangle of 8 m or more a side holding the agent: more than a few pixels,
    // and one run of pixels along every row and every column (the other car aside).
    EXPECT_GT(inside, 8);
    for (int line = 0; line < kSize; ++line)
      for (const bool row : {true, false}) {
        int runs = 0;
        bool was = false;
        for (int at = 0; at < kSize; ++at) {
          const int u = row ? at : line, v = row ? line : at;
          const bool kept = same_pixel(p, before, u, v) && !(u == kSize - 1 && v == 0);
          runs += kept && !was;
          was = kept;
        }
        EXPECT_LE(runs, 1) << (row ? "row " : "column ") << line;
      }
  }
  EXPECT_GT(painted, 0);
}
