// A model's inputs as plain arrays: per agent its history states in its own frame at t, its
// raster, its future (for training and evaluation) and its pose in the map. Built once per data
// set and kept in memory (rasters as uint8), so training renders nothing per epoch.
//
// The agent frame: origin at the agent's centre at t, x along its heading, y to its left
// (catf/dataset/transform.h). Each history state is 7 numbers: x, y (m), vx, vy (m/s), sin and
// cos of the heading relative to the heading at t, and 1 where observed (else all 0).
//
// Neighbours (models that read them, FeatureSpec::neighbours): per history state, the sums over
// the other agents present at that frame within kNeighbourRadius of the agent of their states
// relative to the agent's own at that frame, in the same frame and layout: x, y, vx, vy (their
// differences), sin and cos of their heading relative to the agent's heading at t, and their
// count. Sums, so any number of neighbours fits in one fixed-size state (Trajectron++'s
// additive aggregation); all 0 where the agent itself was not observed.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "catf/dataset/raster.h"
#include "catf/dataset/samples.h"
#include "catf/dataset/tracks.h"
#include "catf/map/drivable_map.h"
#include "catf/map/grid_index.h"
#include "catf/predictor/config.h"

namespace catf::predictor {

constexpr int kStateSize = 7;
constexpr double kNeighbourRadius = 30.0;  // metres

// What the features of a model hold.
// The raster's colour beyond the map's extent for models with unknown_outside_map (distinct from
// the background, the road and every agent colour of dataset::RasterColors).
inline constexpr dataset::Rgb kUnmappedColour{80, 0, 80};

struct FeatureSpec {
  int history = 10;          // states t-history..t
  int future = 50;           // steps t+1..t+future (0: none, for inference)
  int raster_size = 0;       // 0: no raster
  double raster_resolution = 1.0;
  bool partial_history = false;  // agents with missing history frames (t itself always present)
  // Samples with missing future frames (at least half of them present; future_avail says which):
  // tracks from onboard perception have gaps (catf eval --gaps).
  bool partial_future = false;
  bool fill_history = false;  // missing history states filled (ModelConfig::history_fill)
  double dt = 0.1;            // seconds between states (for fill_history)
  bool unknown_outside_map = false;  // the raster paints beyond the map's extent kUnmappedColour
  bool neighbours = false;           // the neighbours' summed states per history state

  int tokens() const { return history + 1; }
  // The same arrays: history, future and raster sizes, the raster's colours beyond the map, and
  // whether neighbours are there.
  bool same_layout(const FeatureSpec& o) const {
    return history == o.history && future == o.future && raster_size == o.raster_size &&
           (raster_size == 0 || unknown_outside_map == o.unknown_outside_map) && neighbours == o.neighbours;
  }
  static FeatureSpec of(const ModelConfig& config, bool with_future);
};

// Which (track, frame) pairs are samples of features of this spec: its history, future and partial
// rules (the stride and types are the caller's).
dataset::SampleOptions sample_options(const FeatureSpec& spec);

struct Features {
  Features() = default;
  explicit Features(const FeatureSpec& s) : spec(s) {}

  FeatureSpec spec;
  std::size_t count = 0;
  std::vector<float> history;              // count x tokens x kStateSize
  std::vector<float> neighbours;           // count x tokens x kStateSize (spec.neighbours), or empty
  std::vector<std::uint8_t> raster;        // count x raster_size x raster_size x 3 (RGB), or empty
  std::vector<float> future;               // count x future x 2 (agent frame), or empty
  std::vector<std::uint8_t> future_avail;  // count x future
  std::vector<double> pose;                // count x 3: x, y, heading of the agent at t (map frame)
  std::vector<std::uint16_t> map_id;       // which map (index into the caller's list of maps)
  // 1 where the agent's position at t is not drivable on its map (a car in a parking lot the map
  // leaves out, on a shoulder, in a driveway); empty or 0: drivable. Not cached: the corpus and
  // append_features take it from the map's index.
  std::vector<std::uint8_t> off_road;
  std::vector<std::string> scene_id, agent_id;
  std::vector<std::int64_t> frame_id;      // the file's frame number of t

  std::size_t raster_bytes() const;        // per agent
  const float* history_of(std::size_t i) const { return history.data() + i * spec.tokens() * kStateSize; }
  const float* neighbours_of(std::size_t i) const { return neighbours.data() + i * spec.tokens() * kStateSize; }
  const std::uint8_t* raster_of(std::size_t i) const { return raster.data() + i * raster_bytes(); }
  const float* future_of(std::size_t i) const { return future.data() + i * spec.future * 2; }
  const std::uint8_t* future_avail_of(std::size_t i) const { return future_avail.data() + i * spec.future; }
  std::size_t bytes() const;
  void clear();
  void reserve(std::size_t n);
  // Appends other (same spec) with its map ids shifted by map_offset.
  void append(const Features& other, std::uint16_t map_offset = 0);
  // The agents at `rows`, in that order.
  Features subset(const std::vector<std::size_t>& rows) const;
};

// One map ready for feature extraction: the index, and the raster's static layer when the spec
// has a raster. `map` may be null (an index loaded from a file: no lane boundaries drawn).
class MapContext {
 public:
  MapContext(const map::DrivableMap* map, const map::GridIndex& index, const FeatureSpec& spec);
  const map::GridIndex& index() const { return *index_; }
  const map::DrivableMap* drivable_map() const { return map_; }
  const dataset::Rasterizer* rasterizer() const { return rasterizer_.get(); }  // null without raster

 private:
  const map::DrivableMap* map_;
  const map::GridIndex* index_;
  std::unique_ptr<dataset::Rasterizer> rasterizer_;
};

// The history of track `track` at local frame `frame`: tokens x kStateSize into out, and the
// agent's pose at t. The agent must be present at t.
void history_features(const dataset::Track& track, std::int64_t frame, int history, float* out, double pose[3]);

// Fills the unobserved states of one history (tokens x kStateSize, the last observed): those
// before the first observed state continue back from it at its velocity (dt seconds a state),
// those between two observed states are interpolated (headings renormalised). Each is then
// marked observed. A history with no observed state is left alone.
void fill_history(float* history, int tokens, double dt);

// The neighbours of track `track` of `recording` over the same states as history_features:
// tokens x kStateSize into out (see the top of this file).
void neighbour_features(const dataset::Recording& recording, std::size_t track, std::int64_t frame, int history,
                        float* out);

// Appends the features of the samples `refs` (dataset::enumerate_samples) to out. Futures are
// taken when out.spec.future > 0 (a missing future step has avail 0). Rasters are rendered with
// the context's rasterizer on `threads` threads (0: hardware concurrency).
void append_features(Features& out, const std::vector<dataset::Recording>& recordings,
                     const std::vector<dataset::SampleRef>& refs, const MapContext& context, std::uint16_t map_id,
                     unsigned threads = 0);

// The agents of a recording at local frame `frame` with enough history for the spec (every frame
// t-history..t observed, or only t with partial_history), in track order.
std::vector<dataset::SampleRef> agents_at_frame(const dataset::Recording& recording, std::uint32_t recording_index,
                                                std::int64_t frame, const FeatureSpec& spec);

// The local frame with the most agents that have their whole history (the earliest of those); with
// partial_history and no such agent anywhere, the frame with the most agents_at_frame; -1 when no
// frame has any.
std::int64_t busiest_frame(const dataset::Recording& recording, const FeatureSpec& spec);

}  // namespace catf::predictor
