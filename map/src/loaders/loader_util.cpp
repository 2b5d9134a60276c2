#include "loader_util.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>

#include "predicates.h"
#include "ring_winding.h"

namespace catf::map::detail {

DrivableMap start_map(const std::string& name, MapFormat format) {
  DrivableMap map;
  map.report.file = name;
  map.report.format = format_name(format);
  return map;
}

void clean_polygon(Polygon& polygon, const std::string& file) {
  const auto clean = [&](Ring& ring, const std::string& which) {
    const std::string where = polygon.id + " " + which;
    for (std::size_t i = 0; i < ring.size(); ++i)
      if (!std::isfinite(ring[i].x) || !std::isfinite(ring[i].y))
        throw MapError(file + ": " + where + ": vertex " + std::to_string(i) + " has a non-finite coordinate");
    try {
      clean_ring(ring, where);
    } catch (const MapError& e) {
      throw ElementError(e.what());  // only the distinct-vertex check is left to fail
    }
  };
  clean(polygon.outer, "outer ring");
  for (std::size_t h = 0; h < polygon.holes.size(); ++h) clean(polygon.holes[h], "hole " + std::to_string(h));
}

void add_element_polygon(DrivableMap& map, Polygon polygon) {
  clean_polygon(polygon, map.report.file);
  add_polygon(map, std::move(polygon));
}

Ring lanelet_ring(const std::vector<Point>& left, std::vector<Point> right) {
  const auto d = [](const Point& a, const Point& b) { return std::hypot(a.x - b.x, a.y - b.y); };
  if (!left.empty() && !right.empty() &&
      d(left.front(), right.back()) + d(left.back(), right.front()) <
          d(left.front(), right.front()) + d(left.back(), right.back()))
    std::reverse(right.begin(), right.end());
  Ring ring = left;
  ring.insert(ring.end(), right.rbegin(), right.rend());
  return ring;
}

bool ring_covers(const Ring& ring, const Point& p) {
  bool on_edge = false;
  return ring_winding(ring, p.x, p.y, on_edge) != 0 || on_edge;
}

double ring_area(const Ring& ring) {
  double twice = 0.0;
  for (std::size_t i = 0, n = ring.size(); i < n; ++i) {
    const Point& a = ring[i];
    const Point& b = ring[(i + 1) % n];
    twice += a.x * b.y - b.x * a.y;
  }
  return std::fabs(twice) / 2.0;
}

bool parse_number(const char* text, double& out) {
  const char* begin = text;
  const char* end = text + std::strlen(text);
  while (begin < end && std::isspace(static_cast<unsigned char>(*begin))) ++begin;
  while (end > begin && std::isspace(static_cast<unsigned char>(end[-1]))) --end;
  if (begin < end && *begin == '+') {  // from_chars refuses a leading '+'
    ++begin;
    if (begin < end && *begin == '-') return false;
  }
  const auto [ptr, ec] = std::from_chars(begin, end, out);
  if (ptr != end || begin == end) return false;
  if (ec == std::errc::result_out_of_range) {
    // Overflow becomes infinity (reported as non-finite); underflow becomes zero.
    const char* e = std::find_if(begin, end, [](char c) { return c == 'e' || c == 'E'; });
    const bool underflow = e + 1 < end && e[1] == '-';
    out = underflow ? 0.0 : (*begin == '-' ? -1.0 : 1.0) * std::numeric_limits<double>::infinity();
    return true;
  }
  return ec == std::errc();
}

namespace {

// Counts brackets outside strings; mismatches are left to the parser.
void check_json_nesting(const std::string& text, const std::string& name) {
  int depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') ++i;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxNesting)
        throw MapError(name + ": JSON nesting deeper than " + std::to_string(kMaxNesting) + " levels at byte " +
                       std::to_string(i));
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
}

}  // namespace

// A pass over the text without building a document: where the parser is, so that an error
// (including a number overflow, which carries no position) can name the element it happened in,
// and what a document would cost. Linear: nlohmann's callback parser rescans a parent array at
// each object's end, quadratic for arrays of objects (GeoJSON features, Argoverse points).
class JsonScan : public nlohmann::json_sax<nlohmann::json> {
 public:
  std::size_t values = 0, containers = 0, keys = 0;
  std::size_t error_byte = 0;
  std::string error;

  bool null() override { return value(); }
  bool boolean(bool) override { return value(); }
  bool number_integer(number_integer_t) override { return value(); }
  bool number_unsigned(number_unsigned_t) override { return value(); }
  bool number_float(number_float_t, const string_t&) override { return value(); }
  bool string(string_t&) override { return value(); }
  bool binary(binary_t&) override { return value(); }
  bool start_object(std::size_t) override { return open(false); }
  bool key(string_t& k) override {
    ++keys;
    path_.back().key = k;
    return true;
  }
  bool end_object() override { return close(); }
  bool start_array(std::size_t) override { return open(true); }
  bool end_array() override { return close(); }
  bool parse_error(std::size_t byte, const std::string&, const nlohmann::detail::exception& e) override {
    error_byte = byte;
    error = e.what();
    return false;
  }
  // "features/3/geometry": the path to the element being parsed.
  std::string where() const {
    std::string w;
    for (const Frame& f : path_) {
      const std::string step = f.array ? std::to_string(f.index) : f.key;
      if (!step.empty()) w += (w.empty() ? "" : "/") + step;
    }
    return w;
  }

 private:
  struct Frame {
    bool array;
    std::size_t index;
    std::string key;
  };
  bool value() {
    ++values;
    if (!path_.empty() && path_.back().array) ++path_.back().index;
    return true;
  }
  bool open(bool array) {
    ++containers;
    path_.push_back({array, 0, {}});
    return true;
  }
  bool close() {
    path_.pop_back();
    if (!path_.empty() && path_.back().array) ++path_.back().index;
    return true;
  }
  std::vector<Frame> path_;
};

nlohmann::json parse_json(const std::string& text, const std::string& name) {
  check_json_nesting(text, name);
  JsonScan scan;
  if (!nlohmann::json::sax_parse(text, &scan)) {
    std::string message = name + ": JSON parse error at byte " + std::to_string(scan.error_byte);
    if (const std::string where = scan.where(); !where.empty()) message += " in " + where;
    throw MapError(message + ": " + scan.error);
  }
  // The document costs about 16 bytes a value, 48 a container and 64 a key (nlohmann's nodes):
  // bounded before it is built, since running out of memory inside the library's destructors
  // would abort rather than throw.
  constexpr double kMaxDocumentBytes = 4.0 * (1u << 30);
  const double bytes = 16.0 * static_cast<double>(scan.values) + 48.0 * static_cast<double>(scan.containers) +
                       64.0 * static_cast<double>(scan.keys);
  if (bytes > kMaxDocumentBytes)
    throw MapError(name + ": a JSON document of " + std::to_string(scan.values) + " values and " +
                   std::to_string(scan.containers) + " arrays and objects would take about " +
                   std::to_string(static_cast<long long>(bytes / 1e9)) + " GB to read; at most 4 GiB");
  return nlohmann::json::parse(text);
}

std::string text_place(const std::string& text, std::ptrdiff_t offset) {
  const std::size_t end = std::min(text.size(), static_cast<std::size_t>(std::max<std::ptrdiff_t>(offset, 0)));
  const auto line = 1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(end), '\n');
  return "byte " + std::to_string(offset) + " (line " + std::to_string(line) + ")";
}

void parse_xml(pugi::xml_document& doc, const std::string& text, const std::string& name) {
  const pugi::xml_parse_result result = doc.load_buffer(text.data(), text.size());
  // An error in a tag that never closes before the end is a file cut short (a copy or a download
  // that stopped), whatever the parser calls the element it was in.
  const auto at = static_cast<std::size_t>(std::max<std::ptrdiff_t>(result.offset, 0));
  if (!result && text.find_first_not_of(" \t\r\n") == std::string::npos)
    throw MapError(name + ": the file is empty, not XML");
  if (!result && (at + 1 >= text.size() || text.find('>', at) == std::string::npos))
    throw MapError(name + ": the file ends early, inside the element at " + text_place(text, result.offset) +
                   " (truncated? the parser says: " + result.description() + ")");
  if (!result)
    throw MapError(name + ": XML parse error at " + text_place(text, result.offset) + ": " + result.description());
  // pugixml parses without recursion; this keeps later tree walks bounded too.
  int depth = 0;
  pugi::xml_node n = doc.first_child();
  if (n) depth = 1;
  while (n) {
    if (depth > kMaxNesting)
      throw MapError(name + ": XML nesting deeper than " + std::to_string(kMaxNesting) + " levels at " +
                     text_place(text, n.offset_debug()));
    if (n.first_child()) {
      n = n.first_child();
      ++depth;
      continue;
    }
    while (n && !n.next_sibling()) {
      n = n.parent();
      --depth;
    }
    if (n) n = n.next_sibling();
  }
}

}  // namespace catf::map::detail
