// Off-road losses for training a predictor (plain arrays in and out; no libtorch types, so the
// predictor wraps them in its own autograd function).
//
// The paper's L_o (Li & Yu eqs. 7-8) is exp(number of off-road waypoints) of a trajectory, exact
// from the grid index. It is piecewise constant in the waypoints: its gradient is zero almost
// everywhere and undefined on the boundary, so it gives a network nothing to descend. Use it to
// report, not to train.
//
// The differentiable surrogate is a signed distance field of the drivable area (negative inside,
// positive outside, metres) rasterised from the exact index at a fine resolution (OpenCV's exact
// Euclidean distance transform, inside and outside combined), sampled bilinearly:
// hinge(p) = relu(d(p) + margin), with its gradient.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "catf/feasibility/error.h"
#include "catf/map/grid_index.h"

namespace catf::feasibility {

// L_o of one trajectory of n waypoints: exp(count of waypoints that are not drivable).
double offroad_loss_exact(const map::GridIndex& index, const map::Point* waypoints, std::size_t n);
// Batch: `trajectories` trajectories of `steps` waypoints each, trajectory-major; out[j] = L_o of j.
void offroad_loss_exact(const map::GridIndex& index, const map::Point* waypoints, std::size_t trajectories,
                        std::size_t steps, double* out);

struct SdfOptions {
  double resolution = 0.1;  // raster cell edge, metres
  double padding = 10.0;    // the raster covers the index's extent plus this much on each side
  // Refuse rasters of more cells than this (about 14 bytes per cell while building, 4 kept).
  std::size_t max_cells = std::size_t{1} << 24;
  unsigned threads = 1;     // for the exact queries at the cell centres (0: hardware concurrency)
  // The hinge is 0 (and flat) outside the map's extent (GridStats::map_extent): there the map says
  // nothing, so a waypoint there is not taught to be off-road (the distance itself is unchanged).
  bool free_outside_map = false;
};

class SignedDistanceField {
 public:
  // Rasterises the drivable area (exact query at every cell centre) and its distance transform.
  // Throws FeasibilityError on a bad resolution or padding, a raster over max_cells, or a raster
  // with no drivable or no undrivable cell.
  static SignedDistanceField build(const map::GridIndex& index, const SdfOptions& options = {});

  // d(x, y) in metres: bilinear between cell centres; beyond the outermost centres, the value at
  // the nearest of them plus the distance to it (continuous, gradient pointing away). Non-finite
  // input gives NaN.
  double distance(double x, double y) const;
  // Batch: d and its gradient (grad_x, grad_y may be null). The gradient of the bilinear
  // interpolant is exact for it (piecewise, discontinuous across cell-centre lines).
  void distance(const double* xs, const double* ys, std::size_t n, double* d, double* grad_x,
                double* grad_y) const;

  // value = relu(d + margin) and its gradient (0 where d + margin <= 0, and outside the map's
  // extent with free_outside_map). Any output may be null.
  void hinge(const double* xs, const double* ys, std::size_t n, double margin, double* value, double* grad_x,
             double* grad_y) const;
  // The same on interleaved float waypoints, as a (n, 2) tensor holds them: xy[2i], xy[2i+1];
  // grad_xy likewise.
  void hinge(const float* xy, std::size_t n, float margin, float* value, float* grad_xy) const;

  double resolution() const { return resolution_; }
  std::size_t nx() const { return nx_; }
  std::size_t ny() const { return ny_; }
  map::Box extent() const;  // of the raster (cell edges)
  // The raw values at the cell centres, row-major from (min_x, min_y); centre (i, j) is at
  // min_x + (i + 0.5) resolution, min_y + (j + 0.5) resolution.
  const std::vector<float>& values() const { return values_; }
  std::size_t bytes() const { return values_.size() * sizeof(float); }

 private:
  SignedDistanceField() = default;
  double x0_ = 0.0, y0_ = 0.0;  // the first cell centre
  double resolution_ = 0.0;
  std::size_t nx_ = 0, ny_ = 0;
  std::vector<float> values_;
  map::Box free_outside_;  // where the hinge applies with free_outside_map (empty: everywhere)
  bool hinged(double x, double y) const { return free_outside_.empty() || free_outside_.contains(x, y); }
};

}  // namespace catf::feasibility
