// The paper's exact L_o and the signed-distance surrogate (OpenCV's exact Euclidean transform).
#include "catf/feasibility/losses.h"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <climits>
#include <cmath>
#include <limits>
#include <string>

namespace catf::feasibility {

double offroad_loss_exact(const map::GridIndex& index, const map::Point* waypoints, std::size_t n) {
  double out = 0.0;
  offroad_loss_exact(index, waypoints, 1, n, &out);
  return out;
}

void offroad_loss_exact(const map::GridIndex& index, const map::Point* waypoints, std::size_t trajectories,
                        std::size_t steps, double* out) {
  std::vector<std::uint8_t> drivable(steps);
  for (std::size_t j = 0; j < trajectories; ++j) {
    index.drivable(waypoints + j * steps, steps, drivable.data());
    std::size_t off = 0;
    for (std::uint8_t d : drivable) off += d == 0;
    out[j] = std::exp(static_cast<double>(off));
  }
}

namespace {

std::string mb(double bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0f MB", bytes / 1e6);
  return buf;
}

}  // namespace

SignedDistanceField SignedDistanceField::build(const map::GridIndex& index, const SdfOptions& options) {
  const double r = options.resolution;
  if (!(r > 0.0) || !std::isfinite(r)) throw FeasibilityError("signed distance field: the resolution must be positive");
  if (!(options.padding >= 0.0) || !std::isfinite(options.padding))
    throw FeasibilityError("signed distance field: the padding must be a finite number >= 0");
  const map::Box e = index.stats().extent;
  if (e.empty()) throw FeasibilityError("signed distance field: the index has an empty extent");
  const double w = e.width() + 2.0 * options.padding, h = e.height() + 2.0 * options.padding;
  const double nxd = std::ceil(w / r), nyd = std::ceil(h / r);
  const double cells = nxd * nyd;
  if (cells > static_cast<double>(options.max_cells) || nxd > INT_MAX / 2 || nyd > INT_MAX / 2) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.0f x %.0f", nxd, nyd);
    throw FeasibilityError(std::string("signed distance field: a raster of ") + buf + " cells at " +
                           std::to_string(r) + " m would need about " + mb(cells * 14.0) + " to build (limit " +
                           std::to_string(options.max_cells) + " cells); use a coarser resolution or raise max_cells");
  }
  const std::size_t nx = static_cast<std::size_t>(nxd), ny = static_cast<std::size_t>(nyd);
  if (nx < 2 || ny < 2) throw FeasibilityError("signed distance field: the raster needs at least 2 x 2 cells");
  SignedDistanceField f;
  f.resolution_ = r;
  f.nx_ = nx;
  f.ny_ = ny;
  const double min_x = e.min_x - options.padding, min_y = e.min_y - options.padding;
  f.x0_ = min_x + 0.5 * r;
  f.y0_ = min_y + 0.5 * r;
  if (options.free_outside_map) f.free_outside_ = index.stats().map_extent;

  // Rasterise: the exact answer at every cell centre, in blocks of rows.
  cv::Mat drivable(static_cast<int>(ny), static_cast<int>(nx), CV_8UC1);
  std::vector<map::Point> centres;
  const std::size_t block_rows = std::max<std::size_t>(1, (std::size_t{1} << 20) / nx);
  std::vector<std::uint8_t> answers;
  for (std::size_t j0 = 0; j0 < ny; j0 += block_rows) {
    const std::size_t j1 = std::min(ny, j0 + block_rows);
    centres.resize((j1 - j0) * nx);
    for (std::size_t j = j0; j < j1; ++j)
      for (std::size_t i = 0; i < nx; ++i)
        centres[(j - j0) * nx + i] = {f.x0_ + static_cast<double>(i) * r, f.y0_ + static_cast<double>(j) * r};
    answers.resize(centres.size());
    if (options.threads == 1)
      index.drivable(centres.data(), centres.size(), answers.data());
    else
      index.drivable_parallel(centres.data(), centres.size(), answers.data(), options.threads);
    for (std::size_t j = j0; j < j1; ++j)
      std::copy(answers.begin() + static_cast<std::ptrdiff_t>((j - j0) * nx),
                answers.begin() + static_cast<std::ptrdiff_t>((j - j0 + 1) * nx), drivable.ptr<std::uint8_t>(static_cast<int>(j)));
  }
  centres = {};
  answers = {};
  const int inside_cells = cv::countNonZero(drivable);
  if (inside_cells == 0) throw FeasibilityError("signed distance field: no cell centre of the raster is drivable");
  if (static_cast<std::size_t>(inside_cells) == nx * ny)
    throw FeasibilityError("signed distance field: every cell centre of the raster is drivable (add padding)");

  // Distances between cell centres, in cells: outside to the nearest drivable centre, inside to the
  // nearest undrivable one. The boundary is taken halfway between, hence the half-cell shift.
  cv::Mat outside;
  cv::compare(drivable, 0, outside, cv::CMP_EQ);
  cv::Mat dist_out, dist_in;
  cv::distanceTransform(outside, dist_out, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  outside.release();
  cv::distanceTransform(drivable, dist_in, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  f.values_.resize(nx * ny);
  for (std::size_t j = 0; j < ny; ++j) {
    const std::uint8_t* d = drivable.ptr<std::uint8_t>(static_cast<int>(j));
    const float* o = dist_out.ptr<float>(static_cast<int>(j));
    const float* in = dist_in.ptr<float>(static_cast<int>(j));
    float* v = f.values_.data() + j * nx;
    for (std::size_t i = 0; i < nx; ++i)
      v[i] = static_cast<float>(d[i] ? -(static_cast<double>(in[i]) - 0.5) * r : (static_cast<double>(o[i]) - 0.5) * r);
  }
  return f;
}

map::Box SignedDistanceField::extent() const {
  const double half = 0.5 * resolution_;
  return map::Box{x0_ - half, y0_ - half, x0_ + (static_cast<double>(nx_) - 0.5) * resolution_,
                  y0_ + (static_cast<double>(ny_) - 0.5) * resolution_};
}

namespace {

struct Sample {
  double d, gx, gy;
};

}  // namespace

// Bilinear between centres; clamped to the outermost centres plus the distance to them outside.
static inline Sample sample_field(const std::vector<float>& values, std::size_t nx, std::size_t ny, double x0,
                                  double y0, double r, double x, double y) {
  if (!std::isfinite(x) || !std::isfinite(y)) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    return {nan, nan, nan};
  }
  const double u = (x - x0) / r, v = (y - y0) / r;
  const double umax = static_cast<double>(nx - 1), vmax = static_cast<double>(ny - 1);
  const double uc = std::clamp(u, 0.0, umax), vc = std::clamp(v, 0.0, vmax);
  const std::size_t i = std::min(static_cast<std::size_t>(uc), nx - 2);
  const std::size_t j = std::min(static_cast<std::size_t>(vc), ny - 2);
  const double fx = uc - static_cast<double>(i), fy = vc - static_cast<double>(j);
  const float* row0 = values.data() + j * nx + i;
  const float* row1 = row0 + nx;
  const double v00 = row0[0], v10 = row0[1], v01 = row1[0], v11 = row1[1];
  Sample s;
  s.d = (1 - fy) * ((1 - fx) * v00 + fx * v10) + fy * ((1 - fx) * v01 + fx * v11);
  s.gx = u == uc ? ((1 - fy) * (v10 - v00) + fy * (v11 - v01)) / r : 0.0;
  s.gy = v == vc ? ((1 - fx) * (v01 - v00) + fx * (v11 - v10)) / r : 0.0;
  if (u != uc || v != vc) {
    const double ox = (u - uc) * r, oy = (v - vc) * r;
    const double dist = std::hypot(ox, oy);
    s.d += dist;
    s.gx += ox / dist;
    s.gy += oy / dist;
  }
  return s;
}

double SignedDistanceField::distance(double x, double y) const {
  return sample_field(values_, nx_, ny_, x0_, y0_, resolution_, x, y).d;
}

void SignedDistanceField::distance(const double* xs, const double* ys, std::size_t n, double* d, double* grad_x,
                                   double* grad_y) const {
  for (std::size_t k = 0; k < n; ++k) {
    const Sample s = sample_field(values_, nx_, ny_, x0_, y0_, resolution_, xs[k], ys[k]);
    if (d) d[k] = s.d;
    if (grad_x) grad_x[k] = s.gx;
    if (grad_y) grad_y[k] = s.gy;
  }
}

void SignedDistanceField::hinge(const double* xs, const double* ys, std::size_t n, double margin, double* value,
                                double* grad_x, double* grad_y) const {
  for (std::size_t k = 0; k < n; ++k) {
    const Sample s = sample_field(values_, nx_, ny_, x0_, y0_, resolution_, xs[k], ys[k]);
    const double v = s.d + margin;
    const bool active = v > 0.0 && hinged(xs[k], ys[k]);
    const bool bad = std::isnan(v);
    if (value) value[k] = bad ? v : (active ? v : 0.0);
    if (grad_x) grad_x[k] = bad ? s.gx : (active ? s.gx : 0.0);
    if (grad_y) grad_y[k] = bad ? s.gy : (active ? s.gy : 0.0);
  }
}

void SignedDistanceField::hinge(const float* xy, std::size_t n, float margin, float* value, float* grad_xy) const {
  for (std::size_t k = 0; k < n; ++k) {
    const Sample s = sample_field(values_, nx_, ny_, x0_, y0_, resolution_, xy[2 * k], xy[2 * k + 1]);
    const double v = s.d + static_cast<double>(margin);
    const bool active = (v > 0.0 && hinged(xy[2 * k], xy[2 * k + 1])) || std::isnan(v);
    if (value) value[k] = static_cast<float>(active ? v : 0.0);
    if (grad_xy) {
      grad_xy[2 * k] = static_cast<float>(active ? s.gx : 0.0);
      grad_xy[2 * k + 1] = static_cast<float>(active ? s.gy : 0.0);
    }
  }
}

}  // namespace catf::feasibility
