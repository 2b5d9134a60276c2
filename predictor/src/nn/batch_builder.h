// Batching: rows of Features as a Batch, and training's augmentations of it (short histories, map crops).
#pragma once

#include <torch/torch.h>

#include <cstddef>
#include <cstdint>
#include <vector>

#include "catf/predictor/features.h"
#include "nn/net.h"

namespace catf::predictor::internal {

// Copies rows of Features into reused buffers and wraps them as a Batch (no allocation once the
// buffers have grown to the largest batch).
class BatchBuilder {
 public:
  Batch build(const Features& f, const std::size_t* rows, std::size_t n, bool with_future);
  // Training augmentation: in about `fraction` of the rows, the oldest 1..history states are
  // blanked (zeros, observed 0), as for an agent seen for a shorter time, and their neighbours
  // with them; drawn from `seed`.
  void cut_histories(double fraction, std::uint64_t seed, std::int64_t rows);
  // Training augmentation: in about `fraction` of the rows' rasters, everything outside a random
  // rectangle around the agent is painted kUnmappedColour, agents excepted, so that a model
  // learns that the map's end is not the road's (dataset::crop_raster_to_rectangle). Drawn from
  // `seed`; `resolution` in metres per pixel.
  void crop_maps(double fraction, std::uint64_t seed, std::int64_t rows, double resolution);

 private:
  std::vector<float> history_, neighbours_, future_, avail_, pose_;
  torch::Tensor raster_u8_, raster_f_;
};

}  // namespace catf::predictor::internal
