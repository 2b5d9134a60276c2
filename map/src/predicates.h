// Exact geometric predicates on double coordinates (internal).
//
// orientation() is a filtered predicate: the double determinant is trusted when it exceeds
// Shewchuk's forward error bound, and otherwise CGAL's exact-predicates kernel decides.
#pragma once

#include <cmath>

namespace catf::map::detail {

// Exact sign of the determinant (b - a) x (c - a): +1 if c is left of a->b, -1 right, 0 collinear.
int orientation_exact(double ax, double ay, double bx, double by, double cx, double cy);

// Does det = left - right have the sign its double value shows, with sum = |left| + |right|?
// Shewchuk's ccwerrboundA = (3 + 16 eps) eps for this evaluation order; the lower bound keeps
// the test away from underflow, and a non-finite sum (overflow) also fails it. Without branches,
// for callers that combine several.
inline bool certain(double det, double sum) {
  return (std::fabs(det) > 3.3306690738754716e-16 * sum) & (sum > 1e-280) & (sum < 1e280);
}

inline int orientation(double ax, double ay, double bx, double by, double cx, double cy) {
  const double left = (bx - ax) * (cy - ay);
  const double right = (by - ay) * (cx - ax);
  const double det = left - right;
  if (certain(det, std::fabs(left) + std::fabs(right))) return det > 0 ? 1 : -1;
  return orientation_exact(ax, ay, bx, by, cx, cy);
}

// Is c on the closed segment a-b?
inline bool on_segment(double ax, double ay, double bx, double by, double cx, double cy) {
  if (cx < (ax < bx ? ax : bx) || cx > (ax < bx ? bx : ax)) return false;
  if (cy < (ay < by ? ay : by) || cy > (ay < by ? by : ay)) return false;
  return orientation(ax, ay, bx, by, cx, cy) == 0;
}

// Orientation of c + (d, d^2) for an infinitesimal d > 0 against a->b (a != b): never 0.
// This symbolic perturbation makes winding numbers well defined at every double point, so
// crossing counts along any path agree (docs/design.md, "How the index is exact").
inline int orientation_perturbed(double ax, double ay, double bx, double by, double cx, double cy) {
  const int o = orientation(ax, ay, bx, by, cx, cy);
  if (o != 0) return o;
  const double dy = by - ay;
  if (dy != 0.0) return dy > 0.0 ? -1 : 1;  // d/dcx of the determinant is -(by - ay)
  return bx > ax ? 1 : -1;                  // d/dcy is (bx - ax)
}

// Contribution of edge a->b to the winding number at c, by the ray from c + (d, d^2) towards +x.
inline int crossing_right(double ax, double ay, double bx, double by, double cx, double cy) {
  if (ay <= cy) {
    if (by > cy && orientation_perturbed(ax, ay, bx, by, cx, cy) > 0) return 1;
  } else if (by <= cy && orientation_perturbed(ax, ay, bx, by, cx, cy) < 0) {
    return -1;
  }
  return 0;
}

// The same by the ray from c + (d, d^2) towards +y.
inline int crossing_up(double ax, double ay, double bx, double by, double cx, double cy) {
  if (ax <= cx) {
    if (bx > cx && orientation_perturbed(ax, ay, bx, by, cx, cy) < 0) return -1;
  } else if (bx <= cx && orientation_perturbed(ax, ay, bx, by, cx, cy) > 0) {
    return 1;
  }
  return 0;
}

// For a boundary cell's query (grid_query.cpp): the winding number change of edge a->b from
// t = (tx, y) to q = (x, y), plus its upward crossing at t, that is crossing_up(t) +
// crossing_right(q) - crossing_right(t); sets `on_edge` (and returns 0) when q lies on the edge.
// The three crossings test the edge's orientation at only two points, q and t, which share one
// product: when the filter certifies both signs (nearly always), q is not on the edge and the
// crossings follow without branches, which a query near an edge would mispredict.
inline int edge_winding(double ax, double ay, double bx, double by, double tx, double x, double y, bool& on_edge) {
  const double left = (bx - ax) * (y - ay);
  const double right_q = (by - ay) * (x - ax), right_t = (by - ay) * (tx - ax);
  const double det_q = left - right_q, det_t = left - right_t;
  if (certain(det_q, std::fabs(left) + std::fabs(right_q)) & certain(det_t, std::fabs(left) + std::fabs(right_t))) {
    const int q_left = det_q > 0, q_right = det_q < 0, t_left = det_t > 0, t_right = det_t < 0;
    const int up = (ay <= y) & (by > y), down = (ay > y) & (by <= y);        // crosses the row of q and t
    const int east = (ax <= tx) & (bx > tx), west = (ax > tx) & (bx <= tx);  // crosses t's column
    return (west & t_left) - (east & t_right) + up * (q_left - t_left) - down * (q_right - t_right);
  }
  if (on_segment(ax, ay, bx, by, x, y)) {
    on_edge = true;
    return 0;
  }
  return crossing_up(ax, ay, bx, by, tx, y) + crossing_right(ax, ay, bx, by, x, y) - crossing_right(ax, ay, bx, by, tx, y);
}

}  // namespace catf::map::detail
