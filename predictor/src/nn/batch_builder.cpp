#include "nn/batch_builder.h"

#include <algorithm>

#include "catf/common/random.h"
#include "catf/dataset/raster_augment.h"
#include "catf/predictor/error.h"

namespace catf::predictor::internal {

using torch::Tensor;

Batch BatchBuilder::build(const Features& f, const std::size_t* rows, std::size_t n, bool with_future) {
  const std::int64_t B = static_cast<std::int64_t>(n), T = f.spec.tokens(), H = f.spec.future;
  const std::size_t hs = static_cast<std::size_t>(T) * kStateSize;
  history_.resize(n * hs);
  pose_.resize(n * 3);
  for (std::size_t i = 0; i < n; ++i) {
    std::copy_n(f.history_of(rows[i]), hs, history_.data() + i * hs);
    for (int c = 0; c < 3; ++c) pose_[i * 3 + c] = static_cast<float>(f.pose[rows[i] * 3 + c]);
  }
  Batch b;
  b.history = torch::from_blob(history_.data(), {B, T, kStateSize}, torch::kFloat32);
  b.pose = torch::from_blob(pose_.data(), {B, 3}, torch::kFloat32);
  if (f.spec.neighbours) {
    neighbours_.resize(n * hs);
    for (std::size_t i = 0; i < n; ++i) std::copy_n(f.neighbours_of(rows[i]), hs, neighbours_.data() + i * hs);
    b.neighbours = torch::from_blob(neighbours_.data(), {B, T, kStateSize}, torch::kFloat32);
  } else {
    neighbours_.clear();
  }
  b.map_id.resize(n);
  for (std::size_t i = 0; i < n; ++i) b.map_id[i] = f.map_id.empty() ? 0 : f.map_id[rows[i]];
  b.off_road.resize(n);
  for (std::size_t i = 0; i < n; ++i) b.off_road[i] = rows[i] < f.off_road.size() ? f.off_road[rows[i]] : 0;
  if (with_future) {
    if (H <= 0 || f.future.empty()) throw PredictorError("training needs features with futures");
    const std::size_t fs = static_cast<std::size_t>(H);
    future_.resize(n * fs * 2);
    avail_.resize(n * fs);
    for (std::size_t i = 0; i < n; ++i) {
      std::copy_n(f.future_of(rows[i]), fs * 2, future_.data() + i * fs * 2);
      const std::uint8_t* a = f.future_avail_of(rows[i]);
      for (std::size_t t = 0; t < fs; ++t) avail_[i * fs + t] = a[t] ? 1.0f : 0.0f;
    }
    b.future = torch::from_blob(future_.data(), {B, H, 2}, torch::kFloat32);
    b.future_avail = torch::from_blob(avail_.data(), {B, H}, torch::kFloat32);
  }
  if (f.spec.raster_size > 0) {
    const std::int64_t S = f.spec.raster_size;
    const std::size_t rb = f.raster_bytes();
    if (!raster_u8_.defined() || raster_u8_.size(0) < B) {
      raster_u8_ = torch::empty({B, S, S, 3}, torch::kUInt8);
      raster_f_ = torch::empty({B, 3, S, S}, torch::kFloat32);
    }
    std::uint8_t* dst = raster_u8_.data_ptr<std::uint8_t>();
    for (std::size_t i = 0; i < n; ++i) std::copy_n(f.raster_of(rows[i]), rb, dst + i * rb);
    Tensor out = raster_f_.narrow(0, 0, B);
    out.copy_(raster_u8_.narrow(0, 0, B).permute({0, 3, 1, 2}));
    out.mul_(1.0f / 255.0f);
    b.raster = out;
  }
  return b;
}

void BatchBuilder::cut_histories(double fraction, std::uint64_t seed, std::int64_t rows) {
  if (!(fraction > 0.0) || history_.empty()) return;
  const std::size_t hs = history_.size() / static_cast<std::size_t>(rows), T = hs / kStateSize;
  if (T < 2) return;
  for (std::int64_t i = 0; i < rows; ++i) {
    std::uint64_t state = seed ^ (static_cast<std::uint64_t>(i) * 0xD1B54A32D192ED03ull);
    if (splitmix64_uniform(state) >= fraction) continue;
    const std::size_t cut = 1 + static_cast<std::size_t>(splitmix64(state) % (T - 1));  // 1..T-1 oldest states
    std::fill_n(history_.data() + static_cast<std::size_t>(i) * hs, cut * kStateSize, 0.0f);
    if (!neighbours_.empty()) std::fill_n(neighbours_.data() + static_cast<std::size_t>(i) * hs, cut * kStateSize, 0.0f);
  }
}

void BatchBuilder::crop_maps(double fraction, std::uint64_t seed, std::int64_t rows, double resolution) {
  if (!(fraction > 0.0) || !raster_f_.defined()) return;
  const std::int64_t S = raster_f_.size(2);
  const std::size_t image = 3 * static_cast<std::size_t>(S * S);
  for (std::int64_t i = 0; i < rows; ++i) {
    std::uint64_t state = seed ^ (static_cast<std::uint64_t>(i) * 0x9E3779B97F4A7C15ull);
    if (splitmix64_uniform(state) >= fraction) continue;
    dataset::crop_raster_to_rectangle(raster_f_.data_ptr<float>() + static_cast<std::size_t>(i) * image,
                                      static_cast<int>(S), resolution, kUnmappedColour, state);
  }
}

}  // namespace catf::predictor::internal
