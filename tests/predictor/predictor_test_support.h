// Small hand-made worlds for the predictor tests: a straight two-way road and vehicles on it.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "catf/dataset/tracks.h"
#include "catf/map/drivable_map.h"
#include "catf/map/grid_index.h"
#include "catf/predictor/config.h"
#include "catf/predictor/features.h"

namespace catf::test {

// Every model kind, for the tests that check a property of each (those that need a network skip
// ModelKind::ConstantVelocity, which has none).
inline constexpr std::array<predictor::ModelKind, 7> kAllModelKinds = {
    predictor::ModelKind::Catf,      predictor::ModelKind::CatfLinear, predictor::ModelKind::Tf,
    predictor::ModelKind::Mtp,       predictor::ModelKind::RasterCnn,  predictor::ModelKind::Trajectron,
    predictor::ModelKind::ConstantVelocity};

// A road [-200, 400] x [-6, 6] and a side street [100, 108] x [6, 200].
inline map::DrivableMap road_map() {
  map::DrivableMap m;
  map::Polygon road;
  road.outer = {{-200, -6}, {400, -6}, {400, 6}, {-200, 6}};
  road.id = "road";
  map::add_polygon(m, road);
  map::Polygon side;
  side.outer = {{100, 6}, {108, 6}, {108, 200}, {100, 200}};
  side.id = "side";
  map::add_polygon(m, side);
  return m;
}

// Vehicles driving along the road at constant speeds (some east at y = -2, some west at y = 2),
// one every `gap` frames, each for `life` frames; 10 Hz.
inline dataset::Recording road_recording(int vehicles, int life = 90, int gap = 7, std::uint64_t seed = 3) {
  dataset::Recording rec;
  rec.source = "handmade";
  rec.format = "interaction";
  rec.scene_id = "road";
  rec.dt = 0.1;
  rec.type_names = {"car"};
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> speed(6.0, 14.0);
  for (int v = 0; v < vehicles; ++v) {
    dataset::Track t;
    t.id = std::to_string(100 + v);
    t.first_frame = static_cast<std::int64_t>(v) * gap;
    const bool east = v % 2 == 0;
    const double s = speed(rng);
    for (int k = 0; k < life; ++k) {
      dataset::AgentState st;
      st.x = east ? -150.0 + s * 0.1 * k : 350.0 - s * 0.1 * k;
      st.y = east ? -2.0 : 2.0;
      st.heading = east ? 0.0 : M_PI;
      st.vx = east ? s : -s;
      st.length = 4.5;
      st.width = 1.8;
      t.states.push_back(st);
      t.present.push_back(1);
    }
    rec.tracks.push_back(std::move(t));
  }
  std::int64_t end = 0;
  for (const dataset::Track& t : rec.tracks) end = std::max(end, t.end_frame());
  rec.frame_count = end;
  rec.index_frames();
  return rec;
}

// Features without a map: agents on arcs of random curvature and speed, in their own frame.
inline predictor::Features arc_features(const predictor::FeatureSpec& spec, std::size_t n, std::uint64_t seed) {
  predictor::Features f{spec};
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> speed(3.0, 12.0), curv(-0.04, 0.04), pos(-50.0, 50.0), head(-3.0, 3.0);
  const int T = spec.tokens();
  for (std::size_t i = 0; i < n; ++i) {
    const double v = speed(rng), k = curv(rng);
    // Position along the arc at time t (s), heading 0 at t = 0: x = sin(k s) / k, y = (1 - cos(k s)) / k.
    const auto at = [&](double t, double& x, double& y, double& th) {
      const double s = v * t;
      th = k * s;
      x = std::abs(k) < 1e-9 ? s : std::sin(k * s) / k;
      y = std::abs(k) < 1e-9 ? 0.0 : (1.0 - std::cos(k * s)) / k;
    };
    for (int j = 0; j < T; ++j) {
      double x, y, th;
      at(0.1 * (j - (T - 1)), x, y, th);
      f.history.insert(f.history.end(), {static_cast<float>(x), static_cast<float>(y), static_cast<float>(v * std::cos(th)),
                                         static_cast<float>(v * std::sin(th)), static_cast<float>(std::sin(th)),
                                         static_cast<float>(std::cos(th)), 1.0f});
    }
    for (int t = 1; t <= spec.future; ++t) {
      double x, y, th;
      at(0.1 * t, x, y, th);
      f.future.push_back(static_cast<float>(x));
      f.future.push_back(static_cast<float>(y));
      f.future_avail.push_back(1);
    }
    if (spec.raster_size > 0) {
      // A raster that encodes the curvature (so a raster model can use it).
      const std::size_t bytes = f.raster_bytes();
      const std::uint8_t shade = static_cast<std::uint8_t>(127 + 127 * k / 0.04);
      for (std::size_t b = 0; b < bytes; ++b) f.raster.push_back(b % 3 == 0 ? shade : 40);
    }
    f.pose.insert(f.pose.end(), {pos(rng), pos(rng), head(rng)});
    f.map_id.push_back(0);
    f.scene_id.push_back("arcs");
    f.agent_id.push_back(std::to_string(i));
    f.frame_id.push_back(0);
    ++f.count;
  }
  if (spec.neighbours) f.neighbours.assign(n * T * predictor::kStateSize, 0.0f);  // alone on their arcs
  return f;
}

// A small configuration that trains in seconds.
inline predictor::ModelConfig tiny_config(predictor::ModelKind kind) {
  predictor::ModelConfig c = predictor::make_config(kind, "cpu");
  c.history = 4;
  c.future = 10;
  c.modes = kind == predictor::ModelKind::RasterCnn ? 1 : 3;
  c.d_model = 16;
  c.heads = 2;
  c.layers = 1;
  c.ffn = 32;
  c.linear_p = 3;
  c.decoder_chunk = 2;
  c.mtp_hidden = 32;
  if (predictor::uses_raster(kind)) c.raster_size = 32;
  c.offroad_loss = false;
  c.batch = 8;
  c.warmup_epochs = 0;
  predictor::validate(c);
  return c;
}

}  // namespace catf::test
