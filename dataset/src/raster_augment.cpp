#include "catf/dataset/raster_augment.h"

#include <cmath>
#include <cstddef>

#include "catf/common/random.h"

namespace catf::dataset {

namespace {

// An agent's box in the raster (the target's green, the others' blue, faded towards the road's
// grey): green or blue above red. The map's colours (greys, the olive divider, the unmapped
// colour, black) are not.
bool agent_pixel(float r, float g, float b) { return g > r + 10.0f / 255.0f || b > r + 10.0f / 255.0f; }

}  // namespace

void crop_raster_to_rectangle(float* px, int size, double resolution, Rgb fill, std::uint64_t& state) {
  const std::int64_t S = size;
  const std::size_t plane = static_cast<std::size_t>(S * S);
  const float colour[3] = {fill.r / 255.0f, fill.g / 255.0f, fill.b / 255.0f};
  // The agent's pixel (RasterOptions' default placement), forward along +u.
  const RasterOptions layout;
  const double u0 = layout.agent_x * static_cast<double>(S), v0 = layout.agent_y * static_cast<double>(S);
  // The rectangle: its orientation, half-sides, and centre relative to the agent in its own axes
  // (the agent inside it); drawn in this order.
  const double phi = 2.0 * M_PI * splitmix64_uniform(state);
  const double a = 4.0 + 56.0 * splitmix64_uniform(state);
  const double b = 4.0 + 56.0 * splitmix64_uniform(state);
  const double ca = a * (2.0 * splitmix64_uniform(state) - 1.0);
  const double cb = b * (2.0 * splitmix64_uniform(state) - 1.0);
  const double c = std::cos(phi), s = std::sin(phi);
  for (std::int64_t v = 0; v < S; ++v)
    for (std::int64_t u = 0; u < S; ++u) {
      const double fwd = (static_cast<double>(u) - u0) * resolution, left = (v0 - static_cast<double>(v)) * resolution;
      const double pa = c * fwd + s * left - ca, pb = -s * fwd + c * left - cb;
      if (std::fabs(pa) <= a && std::fabs(pb) <= b) continue;
      const std::size_t k = static_cast<std::size_t>(v * S + u);
      if (agent_pixel(px[k], px[plane + k], px[2 * plane + k])) continue;
      for (int ch = 0; ch < 3; ++ch) px[static_cast<std::size_t>(ch) * plane + k] = colour[ch];
    }
}

}  // namespace catf::dataset
