#include "map_source.h"

#include "catf/map/error.h"
#include "catf/map/projection.h"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace catf::cli {

map::LoadOptions load_options(const Args& args) {
  map::LoadOptions options;
  // --format names the map's format, unless it names an output format (catf predict --format
  // interpret); --map-format names it either way.
  const std::string format = args.has("--map-format") ? args.get("--map-format")
                             : args.has("--format") && !is_output_format(args.get("--format")) ? args.get("--format")
                                                                                                 : std::string();
  if (!format.empty()) options.format = as_usage_error([&] { return map::parse_format(format); });
  if (args.has("--origin")) {
    const std::string text = args.get("--origin");
    const std::size_t comma = text.find(',');
    if (comma == std::string::npos) throw UsageError("--origin wants LAT,LON, got '" + text + "'");
    options.origin_lat = parse_double(text.substr(0, comma), "--origin latitude");
    options.origin_lon = parse_double(text.substr(comma + 1), "--origin longitude");
    options.origin_set = true;
    as_usage_error([&] { map::UtmProjector(options.origin_lat, options.origin_lon); });  // in range: exit 2, not 1
  }
  options.lenient = args.has("--lenient");
  return options;
}

map::GridOptions grid_options(const Args& args) {
  map::GridOptions options;
  options.cell_size = args.number("--cell-size", 0.0);
  if (args.has("--cell-size") && options.cell_size <= 0.0) throw UsageError("--cell-size must be positive");
  // Progress on stderr, only for builds long enough to wonder about.
  const auto start = std::chrono::steady_clock::now();
  options.progress = [start, last = std::string()](const char* stage, double fraction) mutable {
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (elapsed < 1.0) return;
    const bool tty = ::isatty(2);
    if (!tty && last == stage) return;
    last = stage;
    std::fprintf(stderr, tty ? "\rbuilding index: %-18s %3.0f%%" : "building index: %s %.0f%%\n", stage, 100 * fraction);
    if (tty && fraction >= 1.0) std::fputc('\n', stderr);
  };
  return options;
}

OpenedMap open_map(const Args& args) {
  const std::string path = args.require("--map");
  const auto start = std::chrono::steady_clock::now();
  if (map::GridIndex::is_index_file(path)) {
    OpenedMap opened{std::nullopt, map::GridIndex::load(path), 0.0};
    opened.load_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return opened;
  }
  map::DrivableMap loaded = map::load_map(path, load_options(args));
  const double load_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  map::GridIndex index = [&] {
    try {
      return map::GridIndex::build(loaded, grid_options(args));
    } catch (const map::MapError& e) {  // the build's limits do not know the file
      throw map::MapError(path + ": " + e.what());
    }
  }();
  for (const std::string& w : loaded.report.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  return OpenedMap{std::move(loaded), std::move(index), load_ms};
}

std::string bundled(const std::string& relative) {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  for (const char* up : {"../../data", "../share/catf/data", "../data"}) {
    const std::filesystem::path p = exe.parent_path() / up / relative;
    if (std::filesystem::exists(p, ec)) return p.lexically_normal().string();
  }
  throw map::MapError("cannot find the bundled " + relative + " near " + exe.string());
}

}  // namespace catf::cli
