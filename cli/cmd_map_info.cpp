// catf map-info and catf index: what a map holds and how it was indexed; saving the index.
#include <cstdio>

#include "catf/map/error.h"
#include "commands.h"
#include "map_source.h"

namespace catf::cli {

int cmd_map_info(const std::vector<std::string>& argv) {
  std::set<std::string> switches = kMapSwitches;
  switches.insert("--json");
  const Args args(argv, kMapFlags, switches);
  const OpenedMap opened = open_map(args);
  const map::GridStats& s = opened.index.stats();
  const std::size_t cells = s.nx * s.ny;
  const map::Box extent = opened.map ? opened.map->extent() : s.extent;
  const std::string format = opened.map ? opened.map->report.format : "catf-index";
  const std::size_t vertices = opened.map ? opened.map->report.vertices : 0;
  const std::size_t skipped = opened.map ? opened.map->report.skipped.size() : 0;
  if (args.has("--json")) {
    json::Writer out;
    out.begin_object().field("map", args.get("--map")).field("format", format).field("polygons", s.polygons);
    out.field("vertices", vertices).field("edges", s.edges).field("skipped", skipped).key("extent").begin_object();
    out.field("min_x", extent.min_x).field("min_y", extent.min_y).field("max_x", extent.max_x).field("max_y", extent.max_y);
    out.end_object().key("grid").begin_object().field("nx", s.nx).field("ny", s.ny).field("cell_size", s.cell_size);
    out.field("cells", cells).field("inside", s.inside_cells).field("outside", s.outside_cells);
    out.field("boundary", s.boundary_cells).field("boundary_edge_refs", s.boundary_edge_refs).end_object();
    out.field_fixed("load_ms", opened.load_ms, 3).field_fixed("build_ms", s.build_ms, 3).field("index_bytes", s.bytes);
    print_json(out.end_object());
    return 0;
  }
  std::printf("map        %s (%s)\n", args.get("--map").c_str(), format.c_str());
  std::printf("extent     x %.3f .. %.3f, y %.3f .. %.3f (%.1f x %.1f m)\n", extent.min_x, extent.max_x, extent.min_y,
              extent.max_y, extent.width(), extent.height());
  std::printf("polygons   %zu, %zu vertices, %zu edges\n", s.polygons, vertices, s.edges);
  if (opened.map) {
    std::printf("skipped    %zu element(s)\n", skipped);
    for (const std::string& line : opened.map->report.skipped) std::printf("           %s\n", line.c_str());
  }
  std::printf("grid       %zu x %zu cells of %.4f m\n", s.nx, s.ny, s.cell_size);
  std::printf("cells      %zu inside, %zu outside, %zu boundary (%.2f%%), %zu edge refs\n", s.inside_cells,
              s.outside_cells, s.boundary_cells, 100.0 * s.boundary_cells / static_cast<double>(cells),
              s.boundary_edge_refs);
  std::printf("time       load %.1f ms, index build %.1f ms\n", opened.load_ms, s.build_ms);
  std::printf("memory     %.2f MB for the index\n", s.bytes / 1e6);
  return 0;
}

int cmd_index(const std::vector<std::string>& argv) {
  std::set<std::string> valued = kMapFlags;
  valued.insert("--out");
  const Args args(argv, valued, kMapSwitches);
  const std::string out = args.require("--out");
  const OpenedMap opened = open_map(args);
  opened.index.save(out);
  const map::GridStats& s = opened.index.stats();
  std::fprintf(stderr, "wrote %s: %zu x %zu cells, %zu boundary, %.2f MB, built in %.1f ms\n", out.c_str(), s.nx, s.ny,
               s.boundary_cells, s.bytes / 1e6, s.build_ms);
  return 0;
}

}  // namespace catf::cli
