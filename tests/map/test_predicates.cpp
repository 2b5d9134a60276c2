#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "predicates.h"

namespace catf::map::detail {
namespace {

TEST(Predicates, OrientationSigns) {
  EXPECT_EQ(orientation(0, 0, 1, 0, 0.5, 1), 1);
  EXPECT_EQ(orientation(0, 0, 1, 0, 0.5, -1), -1);
  EXPECT_EQ(orientation(0, 0, 1, 0, 7, 0), 0);
}

TEST(Predicates, OrientationIsExactWhereDoublesFail) {
  // Points on the line y = x near 0.5, perturbed by one ulp: the naive determinant gets many
  // of these wrong; the exact answer is the sign of (cy - cx) for this line through (12,12),(24,24).
  int wrong_naive = 0;
  for (int i = 0; i < 64; ++i) {
    for (int j = 0; j < 64; ++j) {
      const double cx = std::nextafter(0.5, 1.0) + i * 0x1p-53;
      const double cy = 0.5 + j * 0x1p-53;
      const int expected = cy > cx ? 1 : (cy < cx ? -1 : 0);
      EXPECT_EQ(orientation(12, 12, 24, 24, cx, cy), expected) << i << " " << j;
      const double naive = (24 - 12) * (cy - 12) - (24 - 12) * (cx - 12);
      if ((naive > 0 ? 1 : naive < 0 ? -1 : 0) != expected) ++wrong_naive;
    }
  }
  EXPECT_GT(wrong_naive, 0) << "the test points should defeat plain double arithmetic";
}

TEST(Predicates, OnSegmentClosed) {
  EXPECT_TRUE(on_segment(0, 0, 2, 2, 1, 1));
  EXPECT_TRUE(on_segment(0, 0, 2, 2, 0, 0));
  EXPECT_TRUE(on_segment(0, 0, 2, 2, 2, 2));
  EXPECT_FALSE(on_segment(0, 0, 2, 2, 3, 3));
  EXPECT_FALSE(on_segment(0, 0, 2, 2, 1, std::nextafter(1.0, 2.0)));
}

TEST(Predicates, PerturbedCrossingsGiveWindingOfSquare) {
  const double sq[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  auto wind_right = [&](double x, double y) {
    int w = 0;
    for (int i = 0; i < 4; ++i)
      w += crossing_right(sq[i][0], sq[i][1], sq[(i + 1) % 4][0], sq[(i + 1) % 4][1], x, y);
    return w;
  };
  auto wind_up = [&](double x, double y) {
    int w = 0;
    for (int i = 0; i < 4; ++i)
      w += crossing_up(sq[i][0], sq[i][1], sq[(i + 1) % 4][0], sq[(i + 1) % 4][1], x, y);
    return w;
  };
  // Both rays see the same perturbed point, including on edges and vertices.
  const double probes[] = {-1, 0, 0.5, 1, 2};
  for (double x : probes)
    for (double y : probes) EXPECT_EQ(wind_right(x, y), wind_up(x, y)) << x << "," << y;
  EXPECT_EQ(wind_right(0.5, 0.5), 1);
  EXPECT_EQ(wind_right(2, 0.5), 0);
  EXPECT_EQ(wind_right(0, 0), 1);  // (0,0) perturbed up-right lies inside
  EXPECT_EQ(wind_right(1, 1), 0);  // (1,1) perturbed up-right lies outside
}

// edge_winding's branch-free path must equal the three crossings it stands for, on points a
// lattice makes degenerate (on the edge, on its line, at its endpoints' heights and columns,
// axis-parallel edges) and on points one ulp from a long diagonal edge.
TEST(Predicates, EdgeWindingEqualsTheThreeCrossings) {
  const auto expect_same = [](double ax, double ay, double bx, double by, double tx, double x, double y) {
    bool on_edge = false;
    const int w = edge_winding(ax, ay, bx, by, tx, x, y, on_edge);
    const bool on = on_segment(ax, ay, bx, by, x, y);
    const int expected = on ? 0 : crossing_up(ax, ay, bx, by, tx, y) + crossing_right(ax, ay, bx, by, x, y) -
                                      crossing_right(ax, ay, bx, by, tx, y);
    EXPECT_EQ(on_edge, on) << ax << "," << ay << " " << bx << "," << by << " t.x " << tx << " q " << x << "," << y;
    EXPECT_EQ(w, expected) << ax << "," << ay << " " << bx << "," << by << " t.x " << tx << " q " << x << "," << y;
  };
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> lattice(0, 4);
  int on_edges = 0, crossings = 0;
  for (int k = 0; k < 200000; ++k) {
    const double ax = lattice(rng), ay = lattice(rng), bx = lattice(rng), by = lattice(rng);
    if (ax == bx && ay == by) continue;
    const double tx = lattice(rng), x = lattice(rng) * 0.5, y = lattice(rng) * 0.5;
    expect_same(ax, ay, bx, by, tx, x, y);
    on_edges += on_segment(ax, ay, bx, by, x, y);
    crossings += crossing_right(ax, ay, bx, by, x, y) != 0;
  }
  EXPECT_GT(on_edges, 1000) << "the lattice should put many points on edges";
  EXPECT_GT(crossings, 10000);
  for (int i = -8; i <= 8; ++i)
    for (int j = -8; j <= 8; ++j) {
      const double x = 0.5 + i * 0x1p-53, y = 0.5 + j * 0x1p-53;
      expect_same(12, 12, 0.5, 0.5, 0.5 + j * 0x1p-53, x, y);
      expect_same(-1, -1, 3, 3, 0.75, x, y);
      expect_same(3, 3, -1, -1, std::nextafter(y, 2.0), x, y);
    }
}

}  // namespace
}  // namespace catf::map::detail
