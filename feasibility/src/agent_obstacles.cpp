// Stationary agents as obstacles (catf/feasibility/agent_obstacles.h).
#include "catf/feasibility/agent_obstacles.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "catf/feasibility/error.h"

namespace catf::feasibility {

namespace {

using Rect = OrientedRect;

Rect rect_of(const OrientedBox& b) {
  return {b.centre.x, b.centre.y, std::cos(b.heading), std::sin(b.heading), 0.5 * b.length, 0.5 * b.width};
}

// Half the extent of r projected on the unit axis (ux, uy).
double half_extent(const Rect& r, double ux, double uy) {
  return r.hl * std::abs(r.c * ux + r.s * uy) + r.hw * std::abs(-r.s * ux + r.c * uy);
}

bool rects_overlap(const Rect& a, const Rect& b) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  // The four candidate separating axes: each rectangle's length and width directions.
  const double axes[4][2] = {{a.c, a.s}, {-a.s, a.c}, {b.c, b.s}, {-b.s, b.c}};
  for (const auto& u : axes)
    if (std::abs(dx * u[0] + dy * u[1]) > half_extent(a, u[0], u[1]) + half_extent(b, u[0], u[1])) return false;
  return true;
}

// Half the axis-aligned extent of b: {x, y}.
map::Point half_aabb(const OrientedBox& b) {
  const double c = std::abs(std::cos(b.heading)), s = std::abs(std::sin(b.heading));
  return {0.5 * (b.length * c + b.width * s), 0.5 * (b.length * s + b.width * c)};
}

}  // namespace

bool boxes_overlap(const OrientedBox& a, const OrientedBox& b) { return rects_overlap(rect_of(a), rect_of(b)); }

StationaryAgents::StationaryAgents(std::vector<OrientedBox> boxes, std::vector<std::string> ids, double cell)
    : boxes_(std::move(boxes)), ids_(std::move(ids)), cell_(cell) {
  if (ids_.size() != boxes_.size()) throw FeasibilityError("stationary agents: one id per box");
  if (!(cell_ > 0.0)) throw FeasibilityError("stationary agents: the cell size must be positive");
  if (boxes_.empty()) return;
  for (const OrientedBox& b : boxes_) rects_.push_back(rect_of(b));
  double x1 = -std::numeric_limits<double>::infinity(), y1 = x1;
  x0_ = y0_ = std::numeric_limits<double>::infinity();
  for (const OrientedBox& b : boxes_) {
    if (!std::isfinite(b.centre.x) || !std::isfinite(b.centre.y) || !(b.length >= 0.0) || !(b.width >= 0.0) ||
        !std::isfinite(b.heading) || b.length > 1e3 || b.width > 1e3)
      throw FeasibilityError("stationary agents: a box with a non-finite centre or heading, or an extent outside 0..1000 m");
    const map::Point h = half_aabb(b);
    x0_ = std::min(x0_, b.centre.x - h.x), y0_ = std::min(y0_, b.centre.y - h.y);
    x1 = std::max(x1, b.centre.x + h.x), y1 = std::max(y1, b.centre.y + h.y);
  }
  // At most 2^22 cells: a scene spread over more than ~16 km at 8 m gets bigger cells.
  while ((x1 - x0_) / cell_ * (y1 - y0_) / cell_ > double(1 << 22)) cell_ *= 2.0;
  nx_ = static_cast<std::size_t>((x1 - x0_) / cell_) + 1;
  ny_ = static_cast<std::size_t>((y1 - y0_) / cell_) + 1;
  std::vector<std::uint32_t> count(nx_ * ny_ + 1, 0);
  for (const OrientedBox& b : boxes_) {
    std::size_t i0, j0, i1, j1;
    cells_of(b, i0, j0, i1, j1);
    for (std::size_t j = j0; j <= j1; ++j)
      for (std::size_t i = i0; i <= i1; ++i) ++count[j * nx_ + i + 1];
  }
  for (std::size_t c = 1; c < count.size(); ++c) count[c] += count[c - 1];
  start_ = count;
  items_.resize(count.back());
  for (std::uint32_t k = 0; k < boxes_.size(); ++k) {
    std::size_t i0, j0, i1, j1;
    cells_of(boxes_[k], i0, j0, i1, j1);
    for (std::size_t j = j0; j <= j1; ++j)
      for (std::size_t i = i0; i <= i1; ++i) items_[count[j * nx_ + i]++] = k;
  }
}

void StationaryAgents::cells_of(const OrientedBox& b, std::size_t& i0, std::size_t& j0, std::size_t& i1,
                                std::size_t& j1) const {
  const map::Point h = half_aabb(b);
  auto clamp_cell = [&](double v, double origin, std::size_t n) {
    const double c = std::floor((v - origin) / cell_);
    return static_cast<std::size_t>(std::clamp(c, 0.0, static_cast<double>(n - 1)));
  };
  i0 = clamp_cell(b.centre.x - h.x, x0_, nx_), i1 = clamp_cell(b.centre.x + h.x, x0_, nx_);
  j0 = clamp_cell(b.centre.y - h.y, y0_, ny_), j1 = clamp_cell(b.centre.y + h.y, y0_, ny_);
}

long StationaryAgents::find(const std::string& id) const {
  const auto it = std::find(ids_.begin(), ids_.end(), id);
  return it == ids_.end() ? -1 : static_cast<long>(it - ids_.begin());
}

bool StationaryAgents::collides(const OrientedBox& box, const std::vector<std::uint32_t>& skip) const {
  const Rect r = rect_of(box);
  return collides(r.x, r.y, r.c, r.s, r.hl, r.hw, skip);
}

std::vector<std::uint32_t> StationaryAgents::overlapping(const OrientedBox& box) const {
  std::vector<std::uint32_t> out;
  const Rect r = rect_of(box);
  for (std::uint32_t k = 0; k < rects_.size(); ++k)
    if (rects_overlap(r, rects_[k])) out.push_back(k);
  return out;
}

std::vector<std::uint32_t> StationaryAgents::in_line_with(const OrientedBox& box, double lateral, double gap) const {
  const double c = std::cos(box.heading), s = std::sin(box.heading);
  const double cos45 = std::sqrt(0.5);
  // The boxes on the axis, by their signed distance along it; then from the agent outwards on
  // each side while each is within `gap` of the one before.
  std::vector<std::pair<double, std::uint32_t>> line;
  for (std::uint32_t k = 0; k < rects_.size(); ++k) {
    const Rect& r = rects_[k];
    const double dx = r.x - box.centre.x, dy = r.y - box.centre.y;
    if (std::abs(-s * dx + c * dy) <= lateral && std::abs(r.c * c + r.s * s) >= cos45)
      line.emplace_back(c * dx + s * dy, k);
  }
  std::sort(line.begin(), line.end());
  const auto first_ahead = std::lower_bound(line.begin(), line.end(), std::make_pair(0.0, std::uint32_t{0}));
  std::vector<std::uint32_t> out;
  double last = 0.0;
  for (auto it = first_ahead; it != line.end() && it->first - last <= gap; ++it) out.push_back(it->second), last = it->first;
  last = 0.0;
  for (auto it = std::make_reverse_iterator(first_ahead); it != line.rend() && last - it->first <= gap; ++it)
    out.push_back(it->second), last = it->first;
  std::sort(out.begin(), out.end());
  return out;
}

bool StationaryAgents::collides(double x, double y, double c, double s, double hl, double hw,
                                const std::vector<std::uint32_t>& skip) const {
  if (rects_.empty() || !std::isfinite(x) || !std::isfinite(y)) return false;
  // The cells under the footprint's bounding circle: no trigonometry until a cell holds a box.
  const double radius = std::sqrt(hl * hl + hw * hw);
  const double gx0 = std::floor((x - radius - x0_) / cell_), gx1 = std::floor((x + radius - x0_) / cell_);
  const double gy0 = std::floor((y - radius - y0_) / cell_), gy1 = std::floor((y + radius - y0_) / cell_);
  if (gx1 < 0.0 || gy1 < 0.0 || gx0 >= static_cast<double>(nx_) || gy0 >= static_cast<double>(ny_)) return false;
  const std::size_t i0 = static_cast<std::size_t>(std::max(gx0, 0.0)), j0 = static_cast<std::size_t>(std::max(gy0, 0.0));
  const std::size_t i1 = std::min(static_cast<std::size_t>(gx1), nx_ - 1), j1 = std::min(static_cast<std::size_t>(gy1), ny_ - 1);
  const Rect me{x, y, c, s, hl, hw};
  for (std::size_t j = j0; j <= j1; ++j)
    for (std::size_t i = i0; i <= i1; ++i) {
      const std::size_t cell = j * nx_ + i;
      for (std::uint32_t k = start_[cell]; k < start_[cell + 1]; ++k)
        if (rects_overlap(me, rects_[items_[k]]) &&
            std::find(skip.begin(), skip.end(), items_[k]) == skip.end())
          return true;
    }
  return false;
}

bool hypothesis_collides(const StationaryAgents& agents, const map::Point* waypoints, std::size_t steps,
                         const map::Point& start, double heading, double length, double width,
                         const std::vector<std::uint32_t>& skip) {
  if (agents.size() <= skip.size()) return false;  // every box skipped
  // The heading follows the motion once the footprint has moved this far from where it last
  // turned: a parked car's centimetres of jitter would otherwise spin its box into its neighbours.
  constexpr double kStill = 0.5;  // metres
  double c = std::cos(heading), s = std::sin(heading);
  map::Point prev = start;
  for (std::size_t t = 0; t < steps; ++t) {
    const map::Point& p = waypoints[t];
    const double dx = p.x - prev.x, dy = p.y - prev.y, d2 = dx * dx + dy * dy;
    if (d2 > kStill * kStill) {
      const double d = std::sqrt(d2);
      c = dx / d, s = dy / d;
      prev = p;
    }
    if (agents.collides(p.x, p.y, c, s, 0.5 * length, 0.5 * width, skip)) return true;
  }
  return false;
}

}  // namespace catf::feasibility
