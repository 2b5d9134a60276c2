// Other vehicles as obstacles: the footprints of the agents that are stationary at t, and a
// hypothesis's footprint along its waypoints tested against them (oriented rectangles, the
// separating-axis test; touching counts as overlap).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "catf/map/geometry.h"

namespace catf::feasibility {

// An oriented rectangle: centre, heading (radians from +x) along its length.
struct OrientedBox {
  map::Point centre;
  double heading = 0.0;
  double length = 0.0, width = 0.0;
};

// The same rectangle by its unit direction (c, s) and half extents: no trigonometry per test.
struct OrientedRect {
  double x, y, c, s, hl, hw;
};

// Do two rectangles overlap (closed sets)?
bool boxes_overlap(const OrientedBox& a, const OrientedBox& b);

// The stationary agents of one scene at t, in a uniform grid for fast rejection: most waypoints
// are metres from every parked car, and their cell is empty.
class StationaryAgents {
 public:
  StationaryAgents() = default;
  // `ids` name each box's agent (a hypothesis never collides with its own agent).
  StationaryAgents(std::vector<OrientedBox> boxes, std::vector<std::string> ids, double cell = 8.0);

  std::size_t size() const { return boxes_.size(); }
  const std::vector<OrientedBox>& boxes() const { return boxes_; }
  const std::vector<std::string>& ids() const { return ids_; }
  // The index of the agent `id` among the boxes, or -1.
  long find(const std::string& id) const;
  // Does `box` overlap a stationary agent other than those in `skip` (box indexes)?
  bool collides(const OrientedBox& box, const std::vector<std::uint32_t>& skip = {}) const;
  // The same for a footprint centred at (x, y) along the unit direction (c, s), half extents hl, hw.
  bool collides(double x, double y, double c, double s, double hl, double hw,
                const std::vector<std::uint32_t>& skip) const;
  // The boxes `box` overlaps.
  std::vector<std::uint32_t> overlapping(const OrientedBox& box) const;
  // The boxes of the queue `box` stands in: centres within `lateral` m of its length axis (ahead
  // or behind: a tracker's heading may be flipped), headings within 45 degrees of that axis, and
  // along it from `box` outwards on each side, each centre within `gap` m of the one before (a
  // gap wider than that ends the queue). In index order.
  std::vector<std::uint32_t> in_line_with(const OrientedBox& box, double lateral, double gap) const;

 private:
  std::vector<OrientedBox> boxes_;
  std::vector<OrientedRect> rects_;
  std::vector<std::string> ids_;
  double cell_ = 8.0;
  double x0_ = 0.0, y0_ = 0.0;
  std::size_t nx_ = 0, ny_ = 0;
  std::vector<std::uint32_t> start_, items_;  // cell c's boxes: items_[start_[c] .. start_[c+1])
  void cells_of(const OrientedBox& b, std::size_t& i0, std::size_t& j0, std::size_t& i1, std::size_t& j1) const;
};

// Does the footprint (length x width) moving along `waypoints` overlap, at any waypoint, a
// stationary agent not in `skip`? Its heading at each waypoint is the direction of travel from
// the point where it last turned (from `start` for the first), once it is 0.5 m away;
// `heading` is the agent's heading at t, used until it first moves that far. `skip` should hold the
// agent's own box and those its footprint at t already overlaps (an overlap that is there at t is
// the tracks', not the hypothesis's).
bool hypothesis_collides(const StationaryAgents& agents, const map::Point* waypoints, std::size_t steps,
                         const map::Point& start, double heading, double length, double width,
                         const std::vector<std::uint32_t>& skip);

}  // namespace catf::feasibility
