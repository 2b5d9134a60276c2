// Helpers shared by the map loaders (internal).
#pragma once

#include <nlohmann/json.hpp>
#include <pugixml.hpp>

#include <stdexcept>
#include <string>
#include <vector>

#include "catf/map/drivable_map.h"
#include "catf/map/error.h"
#include "catf/map/load.h"

namespace catf::map::detail {

// Deeper nesting is refused before any recursive work is done on the document.
constexpr int kMaxNesting = 256;

// A malformed element (missing reference, short bound, degenerate ring, ill-typed field): fatal,
// unless options.lenient, when the element is skipped with a warning. The message starts with
// the element ("lanelet 30001: ...") but not the file. Non-finite coordinates are never
// ElementErrors: they throw MapError directly, lenient or not.
class ElementError : public catf::Error {
 public:
  using catf::Error::Error;
};

DrivableMap start_map(const std::string& name, MapFormat format);

// Runs build(); an ElementError from it becomes a MapError naming the file or, under lenient,
// a line in report.skipped and report.warnings.
template <class Build>
void per_element(DrivableMap& map, const LoadOptions& options, Build&& build) {
  try {
    build();
  } catch (const ElementError& e) {
    if (!options.lenient) throw MapError(map.report.file + ": " + e.what());
    map.report.skipped.push_back(e.what());
    map.report.warnings.push_back(std::string(e.what()) + " (skipped: lenient)");
  }
}

// Cleans every ring (clean_ring): a non-finite vertex throws MapError, a ring with fewer than
// three distinct vertices throws ElementError. Clean polygons can then go to add_polygon.
void clean_polygon(Polygon& polygon, const std::string& file);

// Cleans, then appends the polygon to the map.
void add_element_polygon(DrivableMap& map, Polygon polygon);

// Lanelet ring from its bounds: left, then right reversed. Both bounds normally run in the
// driving direction; when the right one runs against the left (its ends are closer to the
// opposite ends of the left), it is reversed first so that the ring does not cross itself.
Ring lanelet_ring(const std::vector<Point>& left, std::vector<Point> right);

// Does the ring wind around (x, y) or pass through it? Exact.
bool ring_covers(const Ring& ring, const Point& p);
double ring_area(const Ring& ring);

// A decimal number with optional surrounding whitespace; "nan", "inf" and overflowing values
// parse (to non-finite values) so that callers report them as non-finite coordinates.
bool parse_number(const char* text, double& out);

// Parses JSON after refusing nesting deeper than kMaxNesting; errors name the byte and the
// path being parsed (e.g. "drivable_areas/10707192/area_boundary/3/x").
nlohmann::json parse_json(const std::string& text, const std::string& name);

// Parses XML; errors name the byte offset and line. Also refuses nesting deeper than kMaxNesting.
void parse_xml(pugi::xml_document& doc, const std::string& text, const std::string& name);

// "1 point", "3 points".
inline std::string count_of(std::size_t n, const std::string& noun) {
  return std::to_string(n) + " " + noun + (n == 1 ? "" : "s");
}

// "byte 1234 (line 56)" for an offset into text.
std::string text_place(const std::string& text, std::ptrdiff_t offset);

// Visits every element below `root` in document order without recursion.
template <class Visit>
void for_each_descendant(pugi::xml_node root, Visit&& visit) {
  pugi::xml_node n = root.first_child();
  while (n && n != root) {
    if (n.type() == pugi::node_element) visit(n);
    if (n.first_child()) {
      n = n.first_child();
      continue;
    }
    while (n != root && !n.next_sibling()) n = n.parent();
    if (n != root) n = n.next_sibling();
  }
}

}  // namespace catf::map::detail
