// Rasters: pixels where known content must be, the cached path against the uncached reference,
// PNG files.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "catf/dataset/raster.h"
#include "catf/map/load.h"
#include "test_support.h"

using namespace catf::dataset;
namespace cm = catf::map;

namespace {

// A 200 m x 10 m road (y 0..10) split into two lanes at y = 5, as two polygons sharing an edge.
cm::DrivableMap road() {
  return cm::load_geojson(R"({"type":"FeatureCollection","features":[
    {"type":"Feature","properties":{},"geometry":{"type":"Polygon","coordinates":[[[-100,0],[100,0],[100,5],[-100,5],[-100,0]]]}},
    {"type":"Feature","properties":{},"geometry":{"type":"Polygon","coordinates":[[[-100,5],[100,5],[100,10],[-100,10],[-100,5]]]}}]})",
                          "road.geojson", {});
}

// Target "t" driving east at 10 m/s along y = 2.5; "o" parked at (20, 7.5) heading north.
Recording traffic() {
  Recording r;
  r.scene_id = "road";
  r.frame_count = 40;
  r.intern_type("car");
  Track t, o;
  t.id = "t", o.id = "o";
  for (int k = 0; k < 40; ++k) {
    AgentState s;
    s.x = -10 + 1.0 * k, s.y = 2.5, s.heading = 0, s.vx = 10, s.length = 4, s.width = 2;
    t.states.push_back(s);
    AgentState p;
    p.x = 20, p.y = 7.5, p.heading = M_PI / 2, p.length = 4, p.width = 2;
    o.states.push_back(p);
  }
  t.present.assign(40, 1);
  o.present.assign(40, 1);
  r.tracks = {t, o};
  r.index_frames();
  return r;
}

bool is(const std::uint8_t* px, Rgb c) { return px[0] == c.r && px[1] == c.g && px[2] == c.b; }
// Lines are antialiased: within `tol` of their colour on each channel.
bool near(const std::uint8_t* px, Rgb c, int tol = 24) {
  return std::abs(px[0] - c.r) <= tol && std::abs(px[1] - c.g) <= tol && std::abs(px[2] - c.b) <= tol;
}
std::string str(const std::uint8_t* px) {
  return std::to_string(px[0]) + "," + std::to_string(px[1]) + "," + std::to_string(px[2]);
}

}  // namespace

TEST(Raster, KnownPixels) {
  const cm::DrivableMap map = road();
  const cm::GridIndex index = cm::GridIndex::build(map);
  const auto layer = MapLayer::build(&map, index);
  const RasterOptions o = RasterOptions::paper();
  ASSERT_EQ(o.width, 224);
  ASSERT_DOUBLE_EQ(o.resolution, 0.25);
  const Rasterizer raster(layer, o);
  const Recording rec = traffic();
  const Image img = raster.render(rec, 0, 20);  // target at (10, 2.5)
  ASSERT_EQ(img.width, 224);
  ASSERT_EQ(img.rgb.size(), 224u * 224 * 3);
  // The target's centre sits at (0.25 W, 0.5 H) = pixel (56, 112).
  EXPECT_TRUE(is(img.pixel(56, 112), o.colors.target)) << str(img.pixel(56, 112));
  // Map -> pixel: 1 m = 4 px; the target heads east, so east is +u and north is -v.
  const Eigen::Vector2d other = raster.world_to_pixel(*rec.tracks[0].at(20)) * Eigen::Vector2d(20, 7.5);
  EXPECT_NEAR(other.x(), 56 + 40, 1e-9);
  EXPECT_NEAR(other.y(), 112 - 20, 1e-9);
  EXPECT_TRUE(is(img.pixel(96, 92), o.colors.others)) << str(img.pixel(96, 92));
  // Off the road (y = 20 m is 70 px up): background. On the road, away from edges and agents: drivable.
  EXPECT_TRUE(is(img.pixel(100, 40), o.colors.background)) << str(img.pixel(100, 40));
  EXPECT_TRUE(is(img.pixel(150, 112 - 4), o.colors.drivable)) << str(img.pixel(150, 108));  // (33.5, 3.5)
  // The lane divider at y = 5 (row 102) and the border at y = 10 (row 82), far from agents; one
  // row off, the road again.
  EXPECT_TRUE(near(img.pixel(180, 102), o.colors.lane_divider)) << str(img.pixel(180, 102));
  EXPECT_TRUE(near(img.pixel(180, 82), o.colors.road_border)) << str(img.pixel(180, 82));
  EXPECT_TRUE(near(img.pixel(180, 104), o.colors.drivable)) << str(img.pixel(180, 104));
  EXPECT_TRUE(near(img.pixel(180, 80), o.colors.background)) << str(img.pixel(180, 80));
  // The history: the target 8 frames ago was 8 m behind (32 px), drawn fainter than now.
  const std::uint8_t* old = img.pixel(56 - 32 - 6, 112);
  EXPECT_LT(old[1], o.colors.target.g) << str(old);
  EXPECT_GT(old[1], o.colors.drivable.g) << str(old);
  // The parked car's afterimages coincide with it: still full colour at its centre.
  // Rotation: heading north puts north at +u.
  AgentState north = *rec.tracks[0].at(20);
  north.heading = M_PI / 2;
  const Eigen::Vector2d ahead = raster.world_to_pixel(north) * Eigen::Vector2d(10, 2.5 + 8);
  EXPECT_NEAR(ahead.x(), 56 + 32, 1e-9);
  EXPECT_NEAR(ahead.y(), 112, 1e-9);
}

TEST(Raster, CachedLayerMatchesTheUncachedReference) {
  const cm::DrivableMap map = road();
  const cm::GridIndex index = cm::GridIndex::build(map);
  const Rasterizer raster(MapLayer::build(&map, index), RasterOptions::paper());
  const Recording rec = traffic();
  for (std::int64_t frame : {5, 20, 39}) {
    const Image fast = raster.render(rec, 0, frame);
    Image slow = fast;
    raster.render_uncached(index, rec, 0, frame, slow.rgb.data());
    std::size_t same = 0;
    for (std::size_t i = 0; i < fast.rgb.size(); i += 3) same += fast.rgb[i] == slow.rgb[i] && fast.rgb[i + 1] == slow.rgb[i + 1] && fast.rgb[i + 2] == slow.rgb[i + 2];
    EXPECT_GT(static_cast<double>(same) / (224.0 * 224.0), 0.97) << "frame " << frame;
  }
  // A layer from an index alone (no polygons, so no lane lines) renders too.
  const Rasterizer bare(MapLayer::build(nullptr, index), RasterOptions::paper());
  const Image img = bare.render(rec, 0, 20);
  EXPECT_TRUE(is(img.pixel(180, 102), RasterOptions().colors.drivable));
}

// Beyond the map's extent the layer has the unmapped colour (the background by default), on
// both paths and past the layer's margin; inside the extent, off the road, the background.
TEST(Raster, BeyondTheMapsExtentIsUnmapped) {
  // The road plus a 1 m square at y 30..31, so the extent (x -100..100, y 0..31) holds
  // undrivable ground above the road.
  const cm::DrivableMap map = cm::load_geojson(R"({"type":"FeatureCollection","features":[
    {"type":"Feature","properties":{},"geometry":{"type":"Polygon","coordinates":[[[-100,0],[100,0],[100,10],[-100,10],[-100,0]]]}},
    {"type":"Feature","properties":{},"geometry":{"type":"Polygon","coordinates":[[[-100,30],[-99,30],[-99,31],[-100,31],[-100,30]]]}}]})",
                                               "road.geojson", {});
  const cm::GridIndex index = cm::GridIndex::build(map);
  const Recording rec = traffic();
  Recording far = rec;  // the target near the road's east end, at x = 90
  for (AgentState& s : far.tracks[0].states) s.x += 80;
  const RasterOptions o = RasterOptions::paper();  // 0.25 m/px, the target at pixel (56, 112)
  const auto pixel_at = [&](const Image& img, double forward, double left) {
    return img.pixel(static_cast<int>(56 + forward * 4), static_cast<int>(112 - left * 4));
  };
  // Default colours: unmapped is the background, as before.
  const Image plain = Rasterizer(MapLayer::build(&map, index), o).render(far, 0, 20);
  EXPECT_TRUE(is(pixel_at(plain, 20, 0), o.colors.background)) << str(pixel_at(plain, 20, 0));
  MapLayerOptions lo;
  lo.colors.unmapped = Rgb{80, 0, 80};
  lo.margin = 5.0;
  const Rasterizer raster(MapLayer::build(&map, index, lo), o);
  for (int uncached = 0; uncached < 2; ++uncached) {
    Image img = raster.render(far, 0, 20);
    if (uncached) raster.render_uncached(index, far, 0, 20, img.rgb.data());
    SCOPED_TRACE(uncached ? "uncached" : "cached");
    EXPECT_TRUE(is(pixel_at(img, 5, 0), o.colors.drivable)) << str(pixel_at(img, 5, 0));        // x 95, on the road
    EXPECT_TRUE(is(pixel_at(img, 13, 0), lo.colors.unmapped)) << str(pixel_at(img, 13, 0));    // x 103, in the margin
    EXPECT_TRUE(is(pixel_at(img, 40, 0), lo.colors.unmapped)) << str(pixel_at(img, 40, 0));    // x 130, past the layer
    EXPECT_TRUE(is(pixel_at(img, 0, 17.5), o.colors.background)) << str(pixel_at(img, 0, 17.5));  // y 20, in the extent
    EXPECT_TRUE(is(pixel_at(img, 0, -10), lo.colors.unmapped)) << str(pixel_at(img, 0, -10));  // y -7.5, below it
  }
}

TEST(Raster, SizeResolutionPlacementAndErrors) {
  const cm::DrivableMap map = road();
  const cm::GridIndex index = cm::GridIndex::build(map);
  RasterOptions o;
  o.width = 100, o.height = 60, o.resolution = 0.5, o.agent_x = 0.5, o.agent_y = 0.5;
  MapLayerOptions lo;
  lo.resolution = 0.5;
  const Rasterizer raster(MapLayer::build(&map, index, lo), o);
  const Recording rec = traffic();
  const Image img = raster.render(rec, 0, 20);
  EXPECT_EQ(img.width, 100);
  EXPECT_EQ(img.height, 60);
  EXPECT_TRUE(is(img.pixel(50, 30), o.colors.target));
  EXPECT_THROW(raster.render(rec, 0, 400), DataError);
  EXPECT_THROW(raster.render(rec, 5, 0), DataError);
  o.width = 0;
  EXPECT_THROW(Rasterizer(MapLayer::build(&map, index, lo), o), DataError);
}

TEST(Raster, PngRoundTripAndHypotheses) {
  const cm::DrivableMap map = road();
  const cm::GridIndex index = cm::GridIndex::build(map);
  const Rasterizer raster(MapLayer::build(&map, index), RasterOptions::paper());
  const Recording rec = traffic();
  Image img = raster.render(rec, 0, 10);
  const auto dir = catf::test::temp_dir("png");
  const std::string path = (dir / "a.png").string();
  write_png(path, img);
  const Image back = read_png(path);
  EXPECT_EQ(back.width, img.width);
  EXPECT_EQ(back.rgb, img.rgb);
  std::vector<Hypothesis> hypotheses(2);
  hypotheses[0] = {0.7, {Eigen::Vector2d(1, 2.5), Eigen::Vector2d(2, 2.5)}};
  hypotheses[1] = {0.3, {Eigen::Vector2d(1, 3), Eigen::Vector2d(2, 4)}};
  const Image before = img;
  draw_hypotheses(img, raster.world_to_pixel(*rec.tracks[0].at(10)), hypotheses, {{Eigen::Vector2d(2, 2.5)}});
  EXPECT_NE(img.rgb, before.rgb);
  EXPECT_THROW(read_png((dir / "missing.png").string()), DataError);
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1u);
  std::filesystem::remove_all(dir);
}
