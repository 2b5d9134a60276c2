// Bird's-eye-view rasters (OpenCV inside; no OpenCV type in this header).
//
// An RGB image per sample, as in the paper's figures: the drivable area, lane boundaries, the
// target's box with its history as fading afterimages, the other agents' boxes and histories.
// The image is in the target's frame at t: its heading points right (+u), its left is up (-v).
// The static map layer is rendered once per map (drivable area from the grid index's exact answer
// at each pixel centre, lane boundaries from the polygons' edges) and warped per sample.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "catf/dataset/error.h"
#include "catf/dataset/tracks.h"
#include "catf/map/drivable_map.h"
#include "catf/map/grid_index.h"

namespace catf::dataset {

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
};

struct RasterColors {
  Rgb background{0, 0, 0};         // not drivable
  // Outside the map's extent, where the map says nothing (recordings' maps often end just past
  // the recorded area): the background by default; a colour of its own tells a model that the
  // map ends there, not the road.
  Rgb unmapped{0, 0, 0};
  Rgb drivable{70, 70, 70};
  Rgb road_border{230, 230, 230};  // polygon edges not shared by another polygon
  Rgb lane_divider{150, 150, 60};  // edges shared by two polygons (adjacent lanes, lanelet seams)
  Rgb target{0, 230, 0};
  Rgb others{40, 120, 255};
};

struct RasterOptions {
  int width = 224, height = 224;
  double resolution = 0.25;          // metres per pixel
  // Where the target's centre sits, as fractions of width (from the left) and height (from the
  // top); l5kit's ego_center. Pixel coordinates are OpenCV's: integer values at pixel centres.
  double agent_x = 0.25, agent_y = 0.5;
  int history = 10;                  // afterimages for frames t-history..t-1 (older = fainter)
  bool draw_others = true;          // (lane boundaries: MapLayerOptions::draw_lanes)
  RasterColors colors;

  static RasterOptions paper() { return RasterOptions{}; }  // 224 x 224 at 0.25 m/px, agent at (0.25, 0.5)
};

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // height x width x 3, row-major, R G B
  const std::uint8_t* pixel(int u, int v) const { return rgb.data() + 3 * (static_cast<std::size_t>(v) * width + u); }
};

struct MapLayerOptions {
  double resolution = 0.25;          // metres per pixel of the cached layer
  double margin = 60.0;              // metres of background around the map's extent
  std::size_t max_pixels = std::size_t{1} << 26;  // a bigger map gets a coarser layer (see coarsened())
  unsigned threads = 0;              // for the drivability queries (0: hardware concurrency)
  RasterColors colors;
  bool draw_lanes = true;
};

// The static layer of one map, shared by every sample on it (immutable, thread-safe to read).
class MapLayer {
 public:
  // `map` may be null (an index loaded from a file): then the layer has no lane boundaries.
  static std::shared_ptr<const MapLayer> build(const map::DrivableMap* map, const map::GridIndex& index,
                                               const MapLayerOptions& options = {});
  double resolution() const;
  int width() const;
  int height() const;
  bool coarsened() const;  // the map was too large for max_pixels at the asked resolution
  double build_ms() const;
  const MapLayerOptions& options() const;

  struct Impl;
  explicit MapLayer(std::unique_ptr<Impl> impl);
  ~MapLayer();
  const Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

class Rasterizer {
 public:
  Rasterizer(std::shared_ptr<const MapLayer> layer, RasterOptions options = {});

  // Renders the sample of track `track` at local frame `frame` into rgb (height x width x 3).
  // Allocates nothing per call after the first on each thread; safe to call from several threads.
  void render(const Recording& recording, std::size_t track, std::int64_t frame, std::uint8_t* rgb) const;
  Image render(const Recording& recording, std::size_t track, std::int64_t frame) const;

  // The reference path for the benchmark and tests: the drivable area queried from the index at
  // every pixel centre and the lane boundaries drawn from the polygons, per sample, no cache.
  // (The layer's list of lane-boundary edges is reused; nothing else of it.)
  void render_uncached(const map::GridIndex& index, const Recording& recording, std::size_t track, std::int64_t frame,
                       std::uint8_t* rgb) const;

  // Map frame -> pixel (OpenCV convention, integers at pixel centres) for a target state.
  Eigen::Affine2d world_to_pixel(const AgentState& target) const;
  const RasterOptions& options() const { return options_; }

 private:
  std::shared_ptr<const MapLayer> layer_;
  RasterOptions options_;
};

// Trajectories drawn over a raster like the paper's Fig. 4: each hypothesis as a polyline with a
// dot at its end, coloured by confidence rank, its rank written beside its end where it overlaps
// no other label; the ground truth (may be empty) as white dots; a legend (truth, history, each
// rank's confidence) top right and a scale bar bottom left.
struct Hypothesis {
  double confidence = 0.0;
  std::vector<Eigen::Vector2d> xy;  // map frame
};
void draw_hypotheses(Image& image, const Eigen::Affine2d& world_to_pixel, const std::vector<Hypothesis>& hypotheses,
                     const std::vector<Eigen::Vector2d>& truth = {});
void draw_text(Image& image, int u, int v, const std::string& text, Rgb color, double scale = 0.35);
// A bar of a round length (1, 2 or 5 x 10^k m) with its length written, bottom left.
void draw_scale_bar(Image& image, double pixels_per_metre);

// PNG files (RGB). write_png is atomic: a temporary file beside the target, then rename.
void write_png(const std::string& path, const Image& image);
Image read_png(const std::string& path);

}  // namespace catf::dataset
