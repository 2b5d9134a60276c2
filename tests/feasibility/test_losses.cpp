// L_o (exact) and the signed-distance surrogate: values against exact distances to the polygon
// edges, gradients against finite differences.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "catf/feasibility/losses.h"
#include "feasibility_test_support.h"

namespace {

using catf::feasibility::SdfOptions;
using catf::feasibility::SignedDistanceField;
using catf::map::Point;

double segment_distance(const Point& p, const Point& a, const Point& b) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double len2 = dx * dx + dy * dy;
  double t = len2 > 0 ? ((p.x - a.x) * dx + (p.y - a.y) * dy) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(p.x - (a.x + t * dx), p.y - (a.y + t * dy));
}

// Exact signed distance for maps whose every edge bounds the drivable area (disjoint polygons).
double exact_signed_distance(const catf::map::DrivableMap& map, const Point& p) {
  double d = std::numeric_limits<double>::infinity();
  auto ring_distance = [&](const catf::map::Ring& ring) {
    for (std::size_t i = 0; i < ring.size(); ++i) d = std::min(d, segment_distance(p, ring[i], ring[(i + 1) % ring.size()]));
  };
  for (const auto& poly : map.polygons) {
    ring_distance(poly.outer);
    for (const auto& h : poly.holes) ring_distance(h);
  }
  return catf::map::drivable_exact(map, p.x, p.y) ? -d : d;
}

TEST(OffroadLossExact, IsExpOfTheOffroadCount) {
  const auto index = catf::map::GridIndex::build(catf::test::square_map());
  const Point traj[] = {{1, 1}, {11, 1}, {5, 5}, {-1, 0}, {10, 10}};  // 2 off, (10,10) is a corner
  EXPECT_DOUBLE_EQ(catf::feasibility::offroad_loss_exact(index, traj, 5), std::exp(2.0));
  double out[2];
  const Point two[] = {{1, 1}, {2, 2}, {20, 20}, {30, 30}};
  catf::feasibility::offroad_loss_exact(index, two, 2, 2, out);
  EXPECT_DOUBLE_EQ(out[0], 1.0);
  EXPECT_DOUBLE_EQ(out[1], std::exp(2.0));
}

class Sdf : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    map_ = new catf::map::DrivableMap(catf::test::two_polygon_map());
    index_ = new catf::map::GridIndex(catf::map::GridIndex::build(*map_));
    SdfOptions options;
    options.resolution = 0.05;
    options.padding = 5.0;
    field_ = new SignedDistanceField(SignedDistanceField::build(*index_, options));
  }
  static void TearDownTestSuite() {
    delete field_;
    delete index_;
    delete map_;
  }
  static catf::map::DrivableMap* map_;
  static catf::map::GridIndex* index_;
  static SignedDistanceField* field_;
};
catf::map::DrivableMap* Sdf::map_ = nullptr;
catf::map::GridIndex* Sdf::index_ = nullptr;
SignedDistanceField* Sdf::field_ = nullptr;

TEST_F(Sdf, ValuesMatchExactDistancesWithinTheResolution) {
  const SignedDistanceField& f = *field_;
  EXPECT_DOUBLE_EQ(f.resolution(), 0.05);
  const catf::map::Box e = f.extent();
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> ux(e.min_x, e.max_x), uy(e.min_y, e.max_y);
  double worst = 0.0;
  for (int i = 0; i < 20000; ++i) {
    const Point p{ux(rng), uy(rng)};
    const double exact = exact_signed_distance(*map_, p);
    const double err = std::fabs(f.distance(p.x, p.y) - exact);
    worst = std::max(worst, err);
    ASSERT_LE(err, f.resolution()) << p.x << "," << p.y << " exact " << exact << " field " << f.distance(p.x, p.y);
  }
  // Points 0.2 m to either side of every edge have the right sign.
  for (const auto& poly : map_->polygons) {
    std::vector<const catf::map::Ring*> rings{&poly.outer};
    for (const auto& h : poly.holes) rings.push_back(&h);
    for (const auto* ring : rings)
      for (std::size_t k = 0; k < ring->size(); ++k) {
        const Point a = (*ring)[k], b = (*ring)[(k + 1) % ring->size()];
        const double len = std::hypot(b.x - a.x, b.y - a.y);
        const Point mid{(a.x + b.x) / 2, (a.y + b.y) / 2}, n{-(b.y - a.y) / len, (b.x - a.x) / len};
        for (double side : {-0.2, 0.2}) {
          const Point p{mid.x + side * n.x, mid.y + side * n.y};
          const double exact = exact_signed_distance(*map_, p);
          EXPECT_NEAR(f.distance(p.x, p.y), exact, f.resolution());
          EXPECT_EQ(f.distance(p.x, p.y) < 0, exact < 0);
        }
      }
  }
  RecordProperty("worst_error_m", std::to_string(worst));
}

TEST_F(Sdf, GradientsMatchFiniteDifferences) {
  const SignedDistanceField& f = *field_;
  const double r = f.resolution();
  const double cx0 = f.extent().min_x + 0.5 * r, cy0 = f.extent().min_y + 0.5 * r;
  std::mt19937_64 rng(11);
  const catf::map::Box e = f.extent();
  std::uniform_real_distribution<double> ux(e.min_x - 20, e.max_x + 20), uy(e.min_y - 20, e.max_y + 20);
  const double h = 1e-4 * r;
  int checked = 0;
  for (int i = 0; i < 5000; ++i) {
    const double x = ux(rng), y = uy(rng);
    // Away from the centre lines, where the bilinear gradient jumps.
    const double fu = (x - cx0) / r - std::floor((x - cx0) / r), fv = (y - cy0) / r - std::floor((y - cy0) / r);
    if (fu < 0.01 || fu > 0.99 || fv < 0.01 || fv > 0.99) continue;
    double d, gx, gy;
    f.distance(&x, &y, 1, &d, &gx, &gy);
    const double fdx = (f.distance(x + h, y) - f.distance(x - h, y)) / (2 * h);
    const double fdy = (f.distance(x, y + h) - f.distance(x, y - h)) / (2 * h);
    ASSERT_NEAR(gx, fdx, 1e-5) << x << "," << y;
    ASSERT_NEAR(gy, fdy, 1e-5) << x << "," << y;
    // The hinge, away from its kink.
    const double margin = 0.5;
    if (std::fabs(d + margin) > 10 * h) {
      double v, hx, hy;
      f.hinge(&x, &y, 1, margin, &v, &hx, &hy);
      EXPECT_DOUBLE_EQ(v, std::max(d + margin, 0.0));
      EXPECT_DOUBLE_EQ(hx, d + margin > 0 ? gx : 0.0);
      EXPECT_DOUBLE_EQ(hy, d + margin > 0 ? gy : 0.0);
    }
    ++checked;
  }
  EXPECT_GT(checked, 4000);
  // A point just outside the square's right edge is pushed right; inside the hole, toward the ring.
  double d, gx, gy;
  const double x1 = 10.52, y1 = 5.013;
  f.distance(&x1, &y1, 1, &d, &gx, &gy);
  EXPECT_NEAR(d, 0.52, r);
  EXPECT_NEAR(gx, 1.0, 0.05);
  EXPECT_NEAR(gy, 0.0, 0.05);
}

TEST_F(Sdf, BeyondTheRasterAndNonFinite) {
  const SignedDistanceField& f = *field_;
  // Far east of the map: the distance to the east edge x = 40 grows with the distance itself.
  EXPECT_NEAR(f.distance(1000.0, 10.0), 960.0, f.resolution());
  double d, gx, gy;
  const double x = 1000.0, y = 10.0;
  f.distance(&x, &y, 1, &d, &gx, &gy);
  EXPECT_NEAR(gx, 1.0, 1e-9);
  EXPECT_NEAR(gy, 0.0, 1e-9);
  EXPECT_TRUE(std::isnan(f.distance(std::nan(""), 1.0)));
  EXPECT_TRUE(std::isnan(f.distance(1.0, INFINITY)));
}

TEST_F(Sdf, FloatInterleavedApiMatchesDouble) {
  const SignedDistanceField& f = *field_;
  const float xy[] = {5.0f, 5.0f, 10.3f, 5.0f, 30.0f, 10.0f, -3.0f, -3.0f};
  float value[4], grad[8];
  f.hinge(xy, 4, 0.25f, value, grad);
  for (int i = 0; i < 4; ++i) {
    const double x = xy[2 * i], y = xy[2 * i + 1];
    double v, gx, gy;
    f.hinge(&x, &y, 1, 0.25, &v, &gx, &gy);
    EXPECT_NEAR(value[i], v, 1e-5);
    EXPECT_NEAR(grad[2 * i], gx, 1e-5);
    EXPECT_NEAR(grad[2 * i + 1], gy, 1e-5);
  }
  EXPECT_EQ(value[0], 0.0f);  // deep inside: no loss, no gradient
  EXPECT_EQ(grad[0], 0.0f);
  EXPECT_GT(value[2], 0.0f);  // (30,10) is in the hole, 5 m from its edges
  EXPECT_NEAR(value[2], 5.25f, 0.06f);
}

TEST(SdfBuild, RefusesAbsurdSizesAndBadOptions) {
  const auto index = catf::map::GridIndex::build(catf::test::square_map());
  SdfOptions tiny;
  tiny.resolution = 1e-4;
  catf::test::expect_error([&] { SignedDistanceField::build(index, tiny); }, {"cells", "coarser resolution"});
  SdfOptions bad;
  bad.resolution = 0.0;
  catf::test::expect_error([&] { SignedDistanceField::build(index, bad); }, {"resolution"});
  bad.resolution = 0.1;
  bad.padding = -1;
  catf::test::expect_error([&] { SignedDistanceField::build(index, bad); }, {"padding"});
  SdfOptions coarse;
  coarse.resolution = 0.5;
  coarse.threads = 2;
  const SignedDistanceField f = SignedDistanceField::build(index, coarse);
  EXPECT_EQ(f.values().size(), f.nx() * f.ny());
  EXPECT_EQ(f.bytes(), f.values().size() * sizeof(float));
  EXPECT_NEAR(f.distance(5.0, 5.0), -5.0, 0.5);
}

}  // namespace

namespace {

// With free_outside_map the hinge teaches nothing beyond the map's extent (the map says nothing
// there), and the same beside the road inside it; without it, both are off-road.
TEST(SdfOutsideTheMap, TheHingeIsFlatOutsideTheExtentOnly) {
  const auto index = catf::map::GridIndex::build(catf::test::two_polygon_map());
  const catf::map::Box e = index.stats().map_extent;
  SdfOptions options;
  options.resolution = 0.1;
  options.padding = 5.0;
  const SignedDistanceField plain = SignedDistanceField::build(index, options);
  options.free_outside_map = true;
  const SignedDistanceField free = SignedDistanceField::build(index, options);
  // Beyond the extent's right edge, and below it.
  const double xs[] = {e.max_x + 2.0, e.max_x + 2.0}, ys[] = {0.5 * (e.min_y + e.max_y), e.min_y - 1.0};
  double v[2], gx[2], gy[2];
  free.hinge(xs, ys, 2, 0.25, v, gx, gy);
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(v[k], 0.0) << k;
    EXPECT_EQ(gx[k], 0.0) << k;
    EXPECT_EQ(gy[k], 0.0) << k;
  }
  plain.hinge(xs, ys, 2, 0.25, v, gx, gy);
  EXPECT_GT(v[0], 1.9);
  EXPECT_GT(gx[0], 0.5);  // pointing away from the road
  // Inside the extent, where it is off-road, both fields agree.
  for (double x = e.min_x; x <= e.max_x; x += 0.37)
    for (double y = e.min_y; y <= e.max_y; y += 0.41) {
      double a = 0, b = 0;
      plain.hinge(&x, &y, 1, 0.25, &a, nullptr, nullptr);
      free.hinge(&x, &y, 1, 0.25, &b, nullptr, nullptr);
      ASSERT_EQ(a, b) << x << "," << y;
    }
  const float xy[] = {static_cast<float>(xs[0]), static_cast<float>(ys[0])};
  float fv = 1.0f, fg[2] = {1.0f, 1.0f};
  free.hinge(xy, 1, 0.25f, &fv, fg);
  EXPECT_EQ(fv, 0.0f);
  EXPECT_EQ(fg[0], 0.0f);
}

}  // namespace
