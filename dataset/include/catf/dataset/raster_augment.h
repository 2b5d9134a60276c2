// Training augmentation of a Rasterizer's image (as float planes): a crop that depends on its layout.
#pragma once

#include <cstdint>

#include "catf/dataset/raster.h"

namespace catf::dataset {

// Crops one square raster to a random rectangle around the agent, as a small map's extent looks:
// every pixel outside it is painted `fill`, agents' pixels (green or blue above red) excepted.
// `planes`: 3 planes (R, G, B) of size x size floats in [0, 1], rows from the top, laid out as the
// Rasterizer draws with RasterOptions' default placement (the agent at (size / 4, size / 2),
// heading +u) and RasterColors' agents; `resolution` in metres per pixel. The rectangle's
// orientation (any), half-sides (4-60 m) and centre (the agent inside it) are 5 draws of the
// SplitMix64 stream `state`, in that order.
void crop_raster_to_rectangle(float* planes, int size, double resolution, Rgb fill, std::uint64_t& state);

}  // namespace catf::dataset
