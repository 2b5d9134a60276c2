// Plain geometric types of the map core, in a local metric frame (metres).
#pragma once

#include <string>
#include <vector>

namespace catf::map {

struct Point {
  double x = 0.0;
  double y = 0.0;
};

inline bool operator==(const Point& a, const Point& b) { return a.x == b.x && a.y == b.y; }
inline bool operator!=(const Point& a, const Point& b) { return !(a == b); }

// A ring is stored open: the closing edge from back() to front() is implied.
using Ring = std::vector<Point>;

// A drivable polygon. Each ring encloses the points it winds around (nonzero rule); the polygon's
// region is inside its outer ring and outside every hole. Edges and vertices belong to it.
struct Polygon {
  Ring outer;
  std::vector<Ring> holes;
  std::string id;  // where it came from, e.g. "lanelet 30001"
};

struct Box {
  double min_x = 0.0, min_y = 0.0, max_x = -1.0, max_y = -1.0;  // empty by default

  bool empty() const { return max_x < min_x || max_y < min_y; }
  double width() const { return empty() ? 0.0 : max_x - min_x; }
  double height() const { return empty() ? 0.0 : max_y - min_y; }
  void expand(const Point& p) {
    if (empty()) {
      min_x = max_x = p.x;
      min_y = max_y = p.y;
      return;
    }
    if (p.x < min_x) min_x = p.x;
    if (p.x > max_x) max_x = p.x;
    if (p.y < min_y) min_y = p.y;
    if (p.y > max_y) max_y = p.y;
  }
  bool contains(double x, double y) const { return x >= min_x && x <= max_x && y >= min_y && y <= max_y; }
};

}  // namespace catf::map
