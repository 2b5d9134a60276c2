// Malformed maps: every failure is a MapError naming the file and the element; under lenient the
// malformed elements listed in LoadOptions are skipped with a warning instead.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>

#include "catf/map/error.h"
#include "catf/map/load.h"
#include "test_support.h"

namespace catf::map {
namespace {

using Loader = DrivableMap (*)(const std::string&, const std::string&, const LoadOptions&);

void expect_load_error(Loader load, const std::string& text, const std::string& name,
                       const std::vector<std::string>& parts, bool lenient = false) {
  LoadOptions options;
  options.lenient = lenient;
  std::vector<std::string> all{name};
  all.insert(all.end(), parts.begin(), parts.end());
  test::expect_error<MapError>([&] { load(text, name, options); }, all);
}

LoadOptions lenient() {
  LoadOptions options;
  options.lenient = true;
  return options;
}

bool has_line(const std::vector<std::string>& lines, const std::string& part) {
  return std::any_of(lines.begin(), lines.end(), [&](const std::string& l) { return l.find(part) != std::string::npos; });
}

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// A road lanelet 100 (ways 10, 11) and a second one, 101 (ways 12, 13), about 3 m x 11 m each.
const std::string kOsm = R"(<?xml version='1.0'?>
<osm version='0.6'>
  <node id='1' lat='0.00003' lon='0.0'/>
  <node id='2' lat='0.00003' lon='0.0001'/>
  <node id='3' lat='0.0' lon='0.0'/>
  <node id='4' lat='0.0' lon='0.0001'/>
  <node id='5' lat='0.00003' lon='0.0002'/>
  <node id='6' lat='0.0' lon='0.0002'/>
  <way id='10'><nd ref='1'/><nd ref='2'/></way>
  <way id='11'><nd ref='3'/><nd ref='4'/></way>
  <way id='12'><nd ref='2'/><nd ref='5'/></way>
  <way id='13'><nd ref='4'/><nd ref='6'/></way>
  <relation id='100'><member type='way' ref='10' role='left'/><member type='way' ref='11' role='right'/>
    <tag k='subtype' v='road'/><tag k='type' v='lanelet'/></relation>
  <relation id='101'><member type='way' ref='12' role='left'/><member type='way' ref='13' role='right'/>
    <tag k='type' v='lanelet'/></relation>
</osm>
)";

const std::string kCommonRoad = R"(<?xml version="1.0"?>
<commonRoad commonRoadVersion="2020a">
  <lanelet id="1">
    <leftBound><point><x>0</x><y>3</y></point><point><x>10</x><y>3</y></point></leftBound>
    <rightBound><point><x>0</x><y>0</y></point><point><x>10</x><y>0</y></point></rightBound>
  </lanelet>
  <lanelet id="2">
    <leftBound><point><x>10</x><y>3</y></point><point><x>20</x><y>3</y></point></leftBound>
    <rightBound><point><x>10</x><y>0</y></point><point><x>20</x><y>0</y></point></rightBound>
  </lanelet>
</commonRoad>
)";

const std::string kAv2 = R"({"drivable_areas": {
  "5": {"area_boundary": [{"x": 0, "y": 0, "z": 0}, {"x": 10, "y": 0, "z": 0}, {"x": 10, "y": 5, "z": 0}], "id": 5},
  "6": {"area_boundary": [{"x": 20, "y": 0, "z": 0}, {"x": 30, "y": 0, "z": 0}, {"x": 30, "y": 5, "z": 0}], "id": 6}
}})";

const std::string kGeoJson = R"({"type": "FeatureCollection", "features": [
  {"type": "Feature", "geometry": {"type": "Polygon", "coordinates": [[[0, 0], [10, 0], [10, 10], [0, 0]]]}},
  {"type": "Feature", "geometry": {"type": "Polygon", "coordinates": [[[20, 0], [30, 0], [30, 10], [20, 0]]]}}
]})";

// --- parse errors -----------------------------------------------------------------------------

TEST(LoadBadInput, TruncatedXmlNamesFileAndOffset) {
  expect_load_error(load_lanelet2, kOsm.substr(0, kOsm.size() / 2), "cut.osm", {"the file ends early", "byte", "line"});
  expect_load_error(load_commonroad, kCommonRoad.substr(0, kCommonRoad.size() / 2), "cut.xml",
                    {"the file ends early", "byte"});
  expect_load_error(load_lanelet2, "", "empty.osm", {"empty.osm", "the file is empty"});
}

TEST(LoadBadInput, TruncatedJsonNamesFileAndByte) {
  expect_load_error(load_argoverse2, kAv2.substr(0, kAv2.size() / 2), "cut.json",
                    {"JSON parse error at byte", "drivable_areas/5"});
  expect_load_error(load_geojson, kGeoJson.substr(0, kGeoJson.size() / 2), "cut.geojson",
                    {"JSON parse error at byte", "features/"});
  expect_load_error(load_geojson, "", "empty.geojson", {"JSON parse error at byte"});
}

TEST(LoadBadInput, ACutOffOsmSaysTheFileEndsEarly) {
  // Cut inside an attribute, inside a tag, between elements and before the closing </osm>.
  for (const std::string& cut : {"<node id='3' lat='0.0", "<way id='11'><nd ref='3'", "<way id='12'>", "</osm>"}) {
    SCOPED_TRACE(cut);
    const std::string text = kOsm.substr(0, kOsm.find(cut) + cut.size() - (cut == "</osm>" ? cut.size() : 0));
    expect_load_error(load_lanelet2, text, "cut.osm", {"cut.osm", "the file ends early", "truncated?"});
  }
  // A bad byte in the middle is still a parse error at its place.
  std::string bad = kOsm;
  bad[bad.find("<way id='11'>") + 1] = '!';
  expect_load_error(load_lanelet2, bad, "bad.osm", {"bad.osm", "XML parse error at byte"});
}

// Every prefix and many one-byte corruptions of valid maps either load or throw MapError.
TEST(LoadBadInput, TruncationsAndCorruptionsOnlyEverThrowMapError) {
  const std::pair<Loader, const std::string*> cases[] = {
      {load_lanelet2, &kOsm}, {load_commonroad, &kCommonRoad}, {load_argoverse2, &kAv2}, {load_geojson, &kGeoJson}};
  const std::string replacements = "\"<>/[]{}x-.0\n";
  for (const auto& [load, text] : cases) {
    std::size_t loaded = 0, refused = 0;
    const auto attempt = [&, load = load](const std::string& variant, bool lenient_load) {
      LoadOptions options;
      options.lenient = lenient_load;
      try {
        load(variant, "fuzz", options);
        ++loaded;
      } catch (const MapError& e) {
        EXPECT_EQ(std::string(e.what()).rfind("fuzz: ", 0), 0u) << e.what();
        ++refused;
      } catch (const std::exception& e) {
        ADD_FAILURE() << "not a MapError: " << e.what() << "\ninput:\n" << variant;
      }
    };
    for (std::size_t cut = 0; cut < text->size(); ++cut) attempt(text->substr(0, cut), false);
    for (std::size_t at = 0; at < text->size(); ++at)
      for (char c : replacements) {
        std::string variant = *text;
        variant[at] = c;
        attempt(variant, at % 2 == 0);
      }
    EXPECT_GT(loaded, 0u);
    EXPECT_GT(refused, 0u);
  }
}

// --- non-finite coordinates (never tolerated, not even under lenient) ---------------------------

TEST(LoadBadInput, NonFiniteLanelet2Coordinates) {
  for (const char* bad : {"nan", "inf", "-inf", "1e999"}) {
    SCOPED_TRACE(bad);
    const std::string text = replace(kOsm, "lat='0.00003' lon='0.0001'", std::string("lat='") + bad + "' lon='0.0001'");
    expect_load_error(load_lanelet2, text, "nan.osm", {"lanelet 100", "node 2", "non-finite"});
    expect_load_error(load_lanelet2, text, "nan.osm", {"lanelet 100", "node 2", "non-finite"}, true);
  }
}

TEST(LoadBadInput, LatitudeOutOfRangeNamesTheNode) {
  const std::string text = replace(kOsm, "lat='0.0' lon='0.0002'", "lat='95.0' lon='0.0002'");
  expect_load_error(load_lanelet2, text, "far.osm", {"lanelet 101", "node 6", "out of range"});
}

TEST(LoadBadInput, NonFiniteCommonRoadCoordinates) {
  expect_load_error(load_commonroad, replace(kCommonRoad, "<x>10</x><y>3</y>", "<x>nan</x><y>3</y>"), "nan.xml",
                    {"commonroad lanelet 1", "leftBound point 1", "non-finite"}, true);
  expect_load_error(load_commonroad, replace(kCommonRoad, "<x>0</x><y>0</y>", "<x>0</x><y>-inf</y>"), "inf.xml",
                    {"commonroad lanelet 1", "rightBound point 0", "non-finite"});
  expect_load_error(load_commonroad, replace(kCommonRoad, "<x>0</x><y>0</y>", "<x>0</x><y>1e999</y>"), "big.xml",
                    {"commonroad lanelet 1", "rightBound point 0", "non-finite"});
}

TEST(LoadBadInput, NonFiniteJsonCoordinates) {
  // JSON has no NaN or infinity; an overflowing number is refused while parsing, naming the path.
  expect_load_error(load_argoverse2, replace(kAv2, "\"x\": 10, \"y\": 5", "\"x\": 1e999, \"y\": 5"), "inf.json",
                    {"drivable_areas/5/area_boundary/2/x", "overflow"});
  expect_load_error(load_argoverse2, replace(kAv2, "\"x\": 10, \"y\": 5", "\"x\": NaN, \"y\": 5"), "nan.json",
                    {"JSON parse error at byte", "drivable_areas/5"});
  expect_load_error(load_geojson, replace(kGeoJson, "[10, 0]", "[-1e999, 0]"), "inf.geojson",
                    {"features/0/geometry/coordinates/0/1/0", "overflow"});
}

TEST(LoadBadInput, GeoJsonLonLatOutOfRangeNamesThePosition) {
  LoadOptions options;
  options.origin_set = true;
  const std::string text = R"({"type": "Polygon", "coordinates": [[[0, 0], [0.001, 0], [0.001, 100], [0, 0]]]})";
  test::expect_error<MapError>([&] { load_geojson(text, "deg.geojson", options); },
                   {"deg.geojson", "geojson feature 0 polygon 0 ring 0 position 2", "out of range"});
}

// --- degenerate rings and short bounds --------------------------------------------------------

TEST(LoadBadInput, RingWithTwoDistinctVertices) {
  // Lanelet 100 with the same way on both sides: A B B A has two distinct vertices.
  const std::string osm = replace(kOsm, "ref='11' role='right'", "ref='10' role='right'");
  expect_load_error(load_lanelet2, osm, "flat.osm", {"lanelet 100", "2 distinct vertices"});
  const DrivableMap map = load_lanelet2(osm, "flat.osm", lenient());
  ASSERT_EQ(map.polygons.size(), 1u);
  EXPECT_EQ(map.polygons[0].id, "lanelet 101");
  EXPECT_TRUE(has_line(map.report.skipped, "lanelet 100"));
  EXPECT_TRUE(has_line(map.report.warnings, "lanelet 100"));

  const std::string av2 = replace(kAv2, ", {\"x\": 10, \"y\": 5, \"z\": 0}", "");
  expect_load_error(load_argoverse2, av2, "flat.json", {"drivable_area 5", "2 distinct vertices"});
  EXPECT_EQ(load_argoverse2(av2, "flat.json", lenient()).polygons.size(), 1u);

  const std::string geo = replace(kGeoJson, "[[0, 0], [10, 0], [10, 10], [0, 0]]", "[[0, 0], [10, 0], [10, 0], [0, 0]]");
  expect_load_error(load_geojson, geo, "flat.geojson", {"geojson feature 0 polygon 0", "2 distinct vertices"});
  const DrivableMap g = load_geojson(geo, "flat.geojson", lenient());
  ASSERT_EQ(g.polygons.size(), 1u);
  EXPECT_TRUE(has_line(g.report.warnings, "geojson feature 0 polygon 0"));

  const std::string cr = replace(kCommonRoad, "<point><x>0</x><y>3</y></point><point><x>10</x><y>3</y></point>",
                                 "<point><x>0</x><y>0</y></point><point><x>10</x><y>0</y></point>");
  expect_load_error(load_commonroad, cr, "flat.xml", {"commonroad lanelet 1", "2 distinct vertices"});
  EXPECT_EQ(load_commonroad(cr, "flat.xml", lenient()).polygons.size(), 1u);
}

TEST(LoadBadInput, BoundWithOnePoint) {
  const std::string osm = replace(kOsm, "<way id='10'><nd ref='1'/><nd ref='2'/></way>", "<way id='10'><nd ref='1'/></way>");
  expect_load_error(load_lanelet2, osm, "short.osm", {"lanelet 100", "left bound (way 10) has 1 point"});
  const DrivableMap map = load_lanelet2(osm, "short.osm", lenient());
  EXPECT_EQ(map.polygons.size(), 1u);
  EXPECT_TRUE(has_line(map.report.warnings, "lanelet 100: left bound (way 10) has 1 point"));

  const std::string cr = replace(kCommonRoad, "<point><x>10</x><y>0</y></point></rightBound>", "</rightBound>");
  expect_load_error(load_commonroad, cr, "short.xml", {"commonroad lanelet 1", "rightBound has 1 point"});
  EXPECT_EQ(load_commonroad(cr, "short.xml", lenient()).polygons.size(), 1u);
}

// --- missing references -----------------------------------------------------------------------

TEST(LoadBadInput, MissingNodeReference) {
  const std::string osm = replace(kOsm, "<nd ref='3'/>", "<nd ref='99'/>");
  expect_load_error(load_lanelet2, osm, "hole.osm", {"lanelet 100: way 11 references missing node 99"});
  const DrivableMap map = load_lanelet2(osm, "hole.osm", lenient());
  ASSERT_EQ(map.polygons.size(), 1u);
  EXPECT_EQ(map.polygons[0].id, "lanelet 101");
  EXPECT_TRUE(has_line(map.report.skipped, "lanelet 100: way 11 references missing node 99"));
  EXPECT_TRUE(has_line(map.report.warnings, "lanelet 100: way 11 references missing node 99"));
}

TEST(LoadBadInput, MissingWayReference) {
  const std::string osm = replace(kOsm, "ref='13' role='right'", "ref='55' role='right'");
  expect_load_error(load_lanelet2, osm, "noway.osm", {"lanelet 101: references missing way 55"});
  const DrivableMap map = load_lanelet2(osm, "noway.osm", lenient());
  ASSERT_EQ(map.polygons.size(), 1u);
  EXPECT_TRUE(has_line(map.report.warnings, "lanelet 101: references missing way 55"));
}

TEST(LoadBadInput, LaneletWithoutABound) {
  const std::string osm = replace(kOsm, "<member type='way' ref='13' role='right'/>", "");
  expect_load_error(load_lanelet2, osm, "half.osm", {"lanelet 101: has no right bound"});
}

TEST(LoadBadInput, NodeWithoutCoordinates) {
  const std::string osm = replace(kOsm, "lat='0.00003' lon='0.0'", "lat='north' lon='0.0'");
  expect_load_error(load_lanelet2, osm, "words.osm", {"lanelet 100", "node 1 has no numeric lat/lon"});
}

TEST(LoadBadInput, MultipolygonWhoseWaysDoNotCloseIsClosedByAnEdgeWithAWarning) {
  // Ways 10 (1-2) and 12 (2-5) chain from node 1 to node 5 and stop: the ring 1 2 5 is closed by
  // the edge 5-1, as a polygon's last vertex joins its first (DR_USA_Intersection_GL has such a
  // parking area).
  const std::string area = "<relation id='200'><member type='way' ref='10' role='outer'/>"
                           "<member type='way' ref='12' role='outer'/>"
                           "<tag k='subtype' v='freespace'/><tag k='type' v='multipolygon'/></relation>\n</osm>";
  const std::string osm = replace(kOsm, "</osm>", area);
  const DrivableMap map = load_lanelet2(osm, "open.osm", {});
  ASSERT_EQ(map.polygons.size(), 3u);
  EXPECT_EQ(map.polygons[2].id, "multipolygon 200");
  EXPECT_EQ(map.polygons[2].outer.size(), 3u);
  EXPECT_TRUE(has_line(map.report.warnings, "multipolygon 200: the outer ring's ways (from way 10) end at nodes 5 and 1"));
  EXPECT_TRUE(has_line(map.report.warnings, "closed by a straight edge"));
}

TEST(LoadBadInput, MultipolygonHoleOutsideEveryOuterRing) {
  // Outer rings: the two lanelet quads (way 40 closed, way 41 closed by an edge); the inner ring
  // lies beside both.
  const std::string extra = R"(
  <node id='7' lat='0.001' lon='0.001'/><node id='8' lat='0.001' lon='0.0011'/><node id='9' lat='0.0011' lon='0.001'/>
  <way id='40'><nd ref='1'/><nd ref='2'/><nd ref='4'/><nd ref='3'/><nd ref='1'/></way>
  <way id='41'><nd ref='2'/><nd ref='5'/><nd ref='6'/><nd ref='4'/></way>
  <way id='42'><nd ref='7'/><nd ref='8'/><nd ref='9'/><nd ref='7'/></way>
  <relation id='201'><member type='way' ref='40' role='outer'/><member type='way' ref='41' role='outer'/>
    <member type='way' ref='42' role='inner'/><tag k='subtype' v='parking'/><tag k='type' v='multipolygon'/></relation>
</osm>)";
  const std::string osm = replace(kOsm, "</osm>", extra);
  expect_load_error(load_lanelet2, osm, "island.osm", {"multipolygon 201: inner ring at node 7 lies in no outer ring"});
}

TEST(LoadBadInput, IllTypedArgoverse2Fields) {
  expect_load_error(load_argoverse2, replace(kAv2, "\"area_boundary\"", "\"boundary\""), "f.json",
                    {"drivable_area 5: has no area_boundary array"});
  expect_load_error(load_argoverse2, replace(kAv2, "{\"x\": 0, \"y\": 0, \"z\": 0}", "{\"x\": \"0\", \"y\": 0}"),
                    "f.json", {"drivable_area 5: area_boundary point 0 has no numeric x and y"});
  expect_load_error(load_argoverse2, replace(kAv2, "{\"x\": 20, \"y\": 0, \"z\": 0}", "[20, 0]"), "f.json",
                    {"drivable_area 6: area_boundary point 0 is not an object"});
  const DrivableMap map = load_argoverse2(replace(kAv2, "\"area_boundary\"", "\"boundary\""), "f.json", lenient());
  ASSERT_EQ(map.polygons.size(), 1u);
  EXPECT_EQ(map.polygons[0].id, "drivable_area 6");
  expect_load_error(load_argoverse2, R"({"drivable_areas": {"9": 3}})", "f.json", {"drivable_area 9: is not an object"});
  expect_load_error(load_argoverse2, R"({"lane_segments": {}})", "f.json", {"has no drivable_areas"});
}

TEST(LoadBadInput, IllTypedGeoJson) {
  expect_load_error(load_geojson, replace(kGeoJson, "[20, 0], [30, 0]", "[20, 0], [\"30\", 0]"), "t.geojson",
                    {"geojson feature 1 polygon 0 ring 0 position 1 is not an array of at least two numbers"});
  expect_load_error(load_geojson, replace(kGeoJson, "\"type\": \"Feature\",", "\"type\": \"Thing\","), "t.geojson",
                    {"geojson feature 0: is not a Feature object"});
  expect_load_error(load_geojson, R"({"type": "Polygon", "coordinates": []})", "t.geojson",
                    {"geojson feature 0 polygon 0: coordinates are not an array of rings"});
  expect_load_error(load_geojson, R"({"type": "FeatureCollection"})", "t.geojson", {"has no features array"});
  expect_load_error(load_geojson, "[1, 2]", "t.geojson", {"not a GeoJSON object"});
}

TEST(LoadBadInput, WrongDocumentForTheLoader) {
  expect_load_error(load_lanelet2, kCommonRoad, "x.osm", {"expected <osm>"});
  expect_load_error(load_commonroad, kOsm, "x.xml", {"expected <commonRoad>"});
  expect_load_error(load_argoverse2, kGeoJson, "x.json", {"has no drivable_areas"});
}

// --- files, formats, empty maps ---------------------------------------------------------------

TEST(LoadBadInput, EmptyMapsAreRefusedByLoadMap) {
  const auto dir = test::temp_dir("loaders_empty");
  const std::pair<std::string, std::string> files[] = {
      {"crosswalk_only.osm", replace(replace(kOsm, "v='road'", "v='crosswalk'"), "<tag k='type' v='lanelet'/></relation>\n</osm>",
                                     "<tag k='subtype' v='walkway'/><tag k='type' v='lanelet'/></relation>\n</osm>")},
      {"nothing.geojson", R"({"type": "FeatureCollection", "features": []})"},
      {"nothing.json", R"({"drivable_areas": {}})"},
      {"nothing.xml", "<?xml version=\"1.0\"?><commonRoad commonRoadVersion=\"2020a\"></commonRoad>"},
  };
  for (const auto& [file, text] : files) {
    const std::string path = (dir / file).string();
    test::write_text(path, text);
    test::expect_error<MapError>([&] { load_map(path); }, {path, "no drivable polygon"});
  }
  std::filesystem::remove_all(dir);
}

TEST(LoadBadInput, UnknownFormatAndMissingFile) {
  test::expect_error<MapError>([] { parse_format("shapefile"); }, {"shapefile"});
  const std::string path = "/nonexistent/dir/map_that_is_not_there.osm";
  test::expect_error<MapError>([&] { load_map(path); }, {path, "cannot open"});
}

// --- nesting ----------------------------------------------------------------------------------

TEST(LoadBadInput, DeeplyNestedJson) {
  const std::string deep(100000, '[');
  expect_load_error(load_argoverse2, deep, "deep.json", {"nesting deeper than 256"});
  expect_load_error(load_geojson, deep, "deep.geojson", {"nesting deeper than 256"});
  expect_load_error(load_geojson, "{\"type\": " + std::string(100000, '{'), "deep.geojson", {"nesting deeper than 256"});
  // 256 levels are parsed (and then refused for what they are); 257 are not parsed.
  expect_load_error(load_geojson, std::string(256, '[') + std::string(256, ']'), "ok.geojson", {"not a GeoJSON object"});
  expect_load_error(load_geojson, std::string(257, '[') + std::string(257, ']'), "ok.geojson", {"nesting"});

  const auto dir = test::temp_dir("loaders_deep");
  const std::string path = (dir / "deep.json").string();
  test::write_text(path, "{\"drivable_areas\": " + deep);
  test::expect_error<MapError>([&] { load_map(path); }, {path, "nesting deeper than 256"});
  std::filesystem::remove_all(dir);
}

TEST(LoadBadInput, DeeplyNestedXml) {
  std::string open, close;
  for (int i = 0; i < 100000; ++i) {
    open += "<a>";
    close += "</a>";
  }
  expect_load_error(load_lanelet2, "<osm>" + open + close + "</osm>", "deep.osm", {"nesting deeper than 256", "line"});
  expect_load_error(load_commonroad, "<commonRoad>" + open + close + "</commonRoad>", "deep.xml",
                    {"nesting deeper than 256"});
  expect_load_error(load_commonroad, "<commonRoad>" + open, "open.xml", {"open.xml", "the file ends early"});
}

}  // namespace
}  // namespace catf::map
