// catf query: drivability of points from a CSV file or the command line.
#include <chrono>
#include <cmath>
#include <cstdio>
#include "catf/common/csv.h"
#include "catf/common/file_io.h"
#include "catf/map/error.h"
#include "commands.h"
#include "map_source.h"

namespace catf::cli {
namespace {

// The points and, for the output, each row of the input as CSV text (every column kept, so the
// answer can be joined back), the header first.
struct PointsFile {
  std::vector<map::Point> points;
  std::vector<std::string> rows;
};

std::string csv_row(const std::vector<std::string_view>& fields) {
  std::string row;
  for (std::size_t k = 0; k < fields.size(); ++k) {
    if (k) row += ',';
    csv::append_field(row, std::string(fields[k]));
  }
  return row;
}

// Reads a CSV whose header names columns x and y (any case, in any place; a gzip file too).
PointsFile read_points(const std::string& path) {
  csv::CsvReader reader(read_file(path, text_input("points file", true)), path);
  std::vector<std::string_view> fields;
  if (!reader.next(fields)) throw map::MapError(path + ": empty file, expected a header x,y");
  const std::size_t columns = fields.size();
  const std::size_t xi = csv::column(fields, "x"), yi = csv::column(fields, "y");
  if (xi == std::string::npos || yi == std::string::npos)
    csv::fail(path, reader.line(), "header must name columns x and y, got '" + csv_row(fields) + "'");
  PointsFile file;
  file.rows.push_back(csv_row(fields));
  while (reader.next(fields)) {
    if (fields.size() != columns)
      csv::fail(path, reader.line(),
                "expected " + std::to_string(columns) + " fields, got " + std::to_string(fields.size()));
    file.points.push_back({csv::finite_field(reader, fields[xi], "x"), csv::finite_field(reader, fields[yi], "y")});
    file.rows.push_back(csv_row(fields));
  }
  return file;
}

}  // namespace

int cmd_query(const std::vector<std::string>& argv) {
  std::set<std::string> valued = kMapFlags;
  valued.insert("--points");
  std::set<std::string> switches = kMapSwitches;
  switches.insert("--json");
  const Args args(argv, valued, switches, {{"--xy", 2}});
  if (args.has("--points") == args.has("--xy")) throw UsageError("give exactly one of --points FILE or --xy X Y");
  if (args.all("--xy").size() > 2) throw UsageError("--xy given twice");

  PointsFile input;
  if (args.has("--xy")) {
    const auto& xy = args.all("--xy");
    input.points.push_back({parse_double(xy[0], "--xy X"), parse_double(xy[1], "--xy Y")});
    input.rows = {"x,y", xy[0] + "," + xy[1]};
  } else {
    input = read_points(args.get("--points"));
  }
  const OpenedMap opened = open_map(args);

  std::vector<std::uint8_t> drivable(input.points.size());
  const auto start = std::chrono::steady_clock::now();
  opened.index.drivable(input.points.data(), input.points.size(), drivable.data());
  const double query_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();

  if (args.has("--json")) {
    std::size_t count = 0;
    for (std::uint8_t d : drivable) count += d;
    json::Writer out;
    out.begin_object().field("map", args.get("--map")).field("points", drivable.size()).field("drivable", count);
    out.field("not_drivable", drivable.size() - count);
    out.field("drivable_fraction", drivable.empty() ? 0.0 : static_cast<double>(count) / drivable.size());
    print_json(out.field_fixed("query_ms", query_ms, 3).field_fixed("build_ms", opened.index.stats().build_ms, 3).end_object());
    return 0;
  }
  std::string out = input.rows[0] + ",drivable\n";
  for (std::size_t k = 0; k < drivable.size(); ++k) {
    out += input.rows[k + 1];
    out += drivable[k] ? ",1\n" : ",0\n";
  }
  std::fwrite(out.data(), 1, out.size(), stdout);
  return 0;
}

}  // namespace catf::cli
