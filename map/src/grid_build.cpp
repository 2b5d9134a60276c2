// Building the grid index: edges to cells, then one sweep per row of cell corners that carries
// every ring's winding number from left to right, classifying each cell on the way.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_2_algorithms.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "catf/map/error.h"
#include "grid_layout.h"
#include "predicates.h"

namespace catf::map {
namespace {

using detail::CellEdge;

struct FlatEdge {
  double ax, ay, bx, by;
  std::uint32_t ring;
  bool interior;  // both sides covered by simple polygons sharing this exact segment
};

struct FlatRing {
  std::uint32_t polygon;
  bool is_hole;
};

struct Flat {
  std::vector<FlatEdge> edges;  // numbered polygon by polygon, ring by ring
  std::vector<FlatRing> rings;
  std::vector<std::uint32_t> outer_ring;  // per polygon
};

void add_ring(Flat& flat, const Ring& ring, std::uint32_t polygon, bool is_hole, const std::string& where) {
  const auto ring_id = static_cast<std::uint32_t>(flat.rings.size());
  flat.rings.push_back({polygon, is_hole});
  const std::size_t n = ring.size();
  for (std::size_t k = 0; k < n; ++k) {
    const Point& a = ring[k];
    const Point& b = ring[(k + 1) % n];
    if (!std::isfinite(a.x) || !std::isfinite(a.y))
      throw MapError(where + ": vertex " + std::to_string(k) + " has a non-finite coordinate");
    if (a == b) continue;  // a zero-length edge bounds nothing
    flat.edges.push_back({a.x, a.y, b.x, b.y, ring_id, false});
  }
}

// Marks edges shared, in opposite directions, by two simple hole-free polygons: such a polygon
// lies to the left of each of its edges once oriented counter-clockwise, so a segment used both
// ways has the drivable area on both sides and cannot change a cell's state.
void mark_interior_edges(const DrivableMap& map, Flat& flat) {
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  std::vector<int> direction(map.polygons.size(), 0);  // +1 ccw, -1 cw, 0 not simple or has holes
  std::vector<K::Point_2> pts;
  for (std::size_t p = 0; p < map.polygons.size(); ++p) {
    const Polygon& polygon = map.polygons[p];
    if (!polygon.holes.empty() || polygon.outer.size() < 3) continue;
    pts.clear();
    for (const Point& v : polygon.outer) pts.emplace_back(v.x, v.y);
    if (!CGAL::is_simple_2(pts.begin(), pts.end(), K())) continue;
    const CGAL::Orientation o = CGAL::orientation_2(pts.begin(), pts.end(), K());
    direction[p] = o == CGAL::COUNTERCLOCKWISE ? 1 : (o == CGAL::CLOCKWISE ? -1 : 0);
  }
  struct Use {
    double x0, y0, x1, y1;  // lexicographically smaller endpoint first
    int dir;                // +1 if the ccw-oriented edge runs from (x0,y0) to (x1,y1)
    std::uint32_t edge;
  };
  std::vector<Use> uses;
  for (std::uint32_t e = 0; e < flat.edges.size(); ++e) {
    const FlatEdge& edge = flat.edges[e];
    const int d = direction[flat.rings[edge.ring].polygon];
    if (d == 0) continue;
    const bool forward = edge.ax < edge.bx || (edge.ax == edge.bx && edge.ay < edge.by);
    if (forward)
      uses.push_back({edge.ax, edge.ay, edge.bx, edge.by, d, e});
    else
      uses.push_back({edge.bx, edge.by, edge.ax, edge.ay, -d, e});
  }
  auto key_less = [](const Use& a, const Use& b) {
    if (a.x0 != b.x0) return a.x0 < b.x0;
    if (a.y0 != b.y0) return a.y0 < b.y0;
    if (a.x1 != b.x1) return a.x1 < b.x1;
    return a.y1 < b.y1;
  };
  std::sort(uses.begin(), uses.end(), key_less);
  for (std::size_t begin = 0; begin < uses.size();) {
    std::size_t end = begin + 1;
    while (end < uses.size() && !key_less(uses[begin], uses[end])) ++end;
    bool plus = false, minus = false;
    for (std::size_t k = begin; k < end; ++k) (uses[k].dir > 0 ? plus : minus) = true;
    if (plus && minus)
      for (std::size_t k = begin; k < end; ++k) flat.edges[uses[k].edge].interior = true;
    begin = end;
  }
}

// Does segment a-b meet the closed rectangle? Exact: bounding boxes, then the rectangle's
// corners not all strictly on one side of the line.
bool segment_meets_rect(const FlatEdge& e, double lx, double ly, double hx, double hy) {
  if (std::max(e.ax, e.bx) < lx || std::min(e.ax, e.bx) > hx) return false;
  if (std::max(e.ay, e.by) < ly || std::min(e.ay, e.by) > hy) return false;
  const int o1 = detail::orientation(e.ax, e.ay, e.bx, e.by, lx, ly);
  const int o2 = detail::orientation(e.ax, e.ay, e.bx, e.by, hx, ly);
  const int o3 = detail::orientation(e.ax, e.ay, e.bx, e.by, hx, hy);
  const int o4 = detail::orientation(e.ax, e.ay, e.bx, e.by, lx, hy);
  return !((o1 > 0 && o2 > 0 && o3 > 0 && o4 > 0) || (o1 < 0 && o2 < 0 && o3 < 0 && o4 < 0));
}

// Chooses the cell size (docs/design.md, "Cell size") and lays out the grid.
void lay_out_grid(const Box& box, std::size_t edge_count, const GridOptions& options, GridIndex::Impl& g) {
  const double w = box.width(), h = box.height();
  const double target = std::clamp(options.cells_per_edge * static_cast<double>(edge_count),
                                   static_cast<double>(options.min_cells), static_cast<double>(options.max_cells));
  double cs = options.cell_size;
  if (!(cs >= 0.0) || !std::isfinite(cs)) throw MapError("cell size must be a finite positive number");
  if (cs == 0.0) {
    cs = std::sqrt(std::max(w * h, 1e-12) / target);
    cs = std::max(cs, std::max(w, h) / std::sqrt(static_cast<double>(options.max_cells)) * 0.5);
  }
  const double magnitude = std::max({std::fabs(box.min_x), std::fabs(box.max_x), std::fabs(box.min_y),
                                     std::fabs(box.max_y), w, h});
  // Cell lookups must round far less than the cell margin (1e-3 cells).
  if (magnitude / cs > 1e9)
    throw MapError("map coordinates (up to " + std::to_string(magnitude) + " m) are too large for cells of " +
                   std::to_string(cs) + " m; move the map's origin closer or use larger cells");
  for (;;) {
    const double nx = std::ceil(w / cs) + 2.0, ny = std::ceil(h / cs) + 2.0;
    if (nx * ny <= static_cast<double>(options.max_cells)) {
      g.nx = static_cast<std::uint32_t>(nx);
      g.ny = static_cast<std::uint32_t>(ny);
      break;
    }
    if (options.cell_size > 0.0)
      throw MapError("cell size " + std::to_string(cs) + " m gives " + std::to_string(nx * ny) +
                     " cells, more than the limit of " + std::to_string(options.max_cells));
    cs *= 1.05;
  }
  g.cell_size = cs;
  g.inv_cell_size = 1.0 / cs;
  g.margin = cs * 1e-3;
  g.x0 = box.min_x - cs;  // one empty cell of padding on each side
  g.y0 = box.min_y - cs;
  g.corner_x.resize(g.nx);
  g.corner_y.resize(g.ny);
  for (std::uint32_t i = 0; i < g.nx; ++i) g.corner_x[i] = (g.x0 + (i + 1) * cs) + g.margin;
  for (std::uint32_t j = 0; j < g.ny; ++j) g.corner_y[j] = (g.y0 + (j + 1) * cs) + g.margin;
}

double lo_x(const GridIndex::Impl& g, std::uint32_t i) { return (g.x0 + i * g.cell_size) - g.margin; }
double lo_y(const GridIndex::Impl& g, std::uint32_t j) { return (g.y0 + j * g.cell_size) - g.margin; }

std::uint32_t clamp_index(double f, std::uint32_t n) {
  if (!(f > 0.0)) return 0;
  if (f >= static_cast<double>(n - 1)) return n - 1;
  return static_cast<std::uint32_t>(f);
}

// (cell << 32 | edge) for every cell whose expanded rectangle the edge meets, sorted.
std::vector<std::uint64_t> edge_cell_pairs(const Flat& flat, const GridIndex::Impl& g) {
  std::vector<std::uint64_t> pairs;
  for (std::uint32_t id = 0; id < flat.edges.size(); ++id) {
    const FlatEdge& e = flat.edges[id];
    const double minx = std::min(e.ax, e.bx), maxx = std::max(e.ax, e.bx);
    const double miny = std::min(e.ay, e.by), maxy = std::max(e.ay, e.by);
    const std::uint32_t i0 = clamp_index(std::floor((minx - g.x0) * g.inv_cell_size) - 1.0, g.nx);
    const std::uint32_t i1 = clamp_index(std::floor((maxx - g.x0) * g.inv_cell_size) + 1.0, g.nx);
    for (std::uint32_t i = i0; i <= i1; ++i) {
      // The edge's y-range over this column (approximate; the exact test below decides).
      const double cx0 = std::max(minx, lo_x(g, i)), cx1 = std::min(maxx, g.corner_x[i]);
      if (cx0 > cx1) continue;
      double ylo = miny, yhi = maxy;
      if (e.ax != e.bx) {
        const double slope = (e.by - e.ay) / (e.bx - e.ax);
        const double y0 = e.ay + (cx0 - e.ax) * slope, y1 = e.ay + (cx1 - e.ax) * slope;
        ylo = std::max(miny, std::min(y0, y1));
        yhi = std::min(maxy, std::max(y0, y1));
      }
      const std::uint32_t j0 = clamp_index(std::floor((ylo - g.y0) * g.inv_cell_size) - 1.0, g.ny);
      const std::uint32_t j1 = clamp_index(std::floor((yhi - g.y0) * g.inv_cell_size) + 1.0, g.ny);
      for (std::uint32_t j = j0; j <= j1; ++j) {
        if (segment_meets_rect(e, lo_x(g, i), lo_y(g, j), g.corner_x[i], g.corner_y[j]))
          pairs.push_back((static_cast<std::uint64_t>(j) * g.nx + i) << 32 | id);
      }
    }
  }
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

// Winding numbers of every ring at the current corner of the sweep, and which polygons cover it.
class SweepState {
 public:
  SweepState(const Flat& flat, std::size_t polygons)
      : flat_(flat), winding_(flat.rings.size(), 0), outer_(polygons, 0), holes_nonzero_(polygons, 0) {}

  void add(std::uint32_t ring, int dw) {
    const FlatRing& r = flat_.rings[ring];
    const bool before = covers(r.polygon);
    const int old = winding_[ring];
    winding_[ring] = old + dw;
    if (r.is_hole)
      holes_nonzero_[r.polygon] += (winding_[ring] != 0) - (old != 0);
    else
      outer_[r.polygon] = winding_[ring];
    covering_ += covers(r.polygon) - before;
  }

  bool covers(std::uint32_t polygon) const { return outer_[polygon] != 0 && holes_nonzero_[polygon] == 0; }
  int winding(std::uint32_t ring) const { return winding_[ring]; }
  int outer(std::uint32_t polygon) const { return outer_[polygon]; }
  int holes_nonzero(std::uint32_t polygon) const { return holes_nonzero_[polygon]; }
  long covering() const { return covering_; }

 private:
  const Flat& flat_;
  std::vector<int> winding_;
  std::vector<int> outer_;
  std::vector<int> holes_nonzero_;
  long covering_ = 0;
};

// Appends the run of records of a boundary cell whose local edges are pairs [b, e), with
// reference corner (sx, sy).
void add_boundary_run(const Flat& flat, const SweepState& sweep, const std::uint64_t* b, const std::uint64_t* e,
                      double sx, double sy, std::vector<detail::Record>& out) {
  const std::size_t cell_at = out.size();
  out.push_back({});
  std::uint32_t polygon_count = 0;
  for (const std::uint64_t* p = b; p != e;) {
    const std::uint32_t polygon = flat.rings[flat.edges[static_cast<std::uint32_t>(*p)].ring].polygon;
    const std::size_t polygon_at = out.size();
    out.push_back({});
    detail::PolygonHeader header{};
    bool outer_local = false;
    int local_holes_nonzero = 0;
    while (p != e && flat.rings[flat.edges[static_cast<std::uint32_t>(*p)].ring].polygon == polygon) {
      const std::uint32_t ring = flat.edges[static_cast<std::uint32_t>(*p)].ring;
      const std::size_t ring_at = out.size();
      out.push_back({});
      detail::RingHeader ring_header{};
      ring_header.base = sweep.winding(ring);
      ring_header.is_hole = flat.rings[ring].is_hole ? 1u : 0u;
      for (; p != e && flat.edges[static_cast<std::uint32_t>(*p)].ring == ring; ++p) {
        const FlatEdge& edge = flat.edges[static_cast<std::uint32_t>(*p)];
        ring_header.base -= detail::crossing_up(edge.ax, edge.ay, edge.bx, edge.by, sx, sy);
        detail::Record r;
        r.edge = {edge.ax, edge.ay, edge.bx, edge.by};
        out.push_back(r);
        ++ring_header.edge_count;
      }
      if (ring_header.is_hole)
        local_holes_nonzero += sweep.winding(ring) != 0;
      else
        outer_local = true;
      out[ring_at].ring = ring_header;
      ++header.ring_count;
    }
    const bool outer_winds = sweep.outer(polygon) != 0;
    header.outer_inside = !outer_local && outer_winds;
    header.can_cover = (outer_local || outer_winds) && sweep.holes_nonzero(polygon) == local_holes_nonzero;
    out[polygon_at].polygon = header;
    ++polygon_count;
  }
  detail::CellHeader cell{};
  cell.record_count = static_cast<std::uint32_t>(out.size() - cell_at);
  cell.polygon_count = polygon_count;
  out[cell_at].cell = cell;
}

// Counts the polygons among the cell's local edges that cover the corner.
long local_covering(const Flat& flat, const SweepState& sweep, const std::uint64_t* b, const std::uint64_t* e) {
  long count = 0;
  std::uint32_t last = ~0u;
  for (const std::uint64_t* p = b; p != e; ++p) {
    const std::uint32_t polygon = flat.rings[flat.edges[static_cast<std::uint32_t>(*p)].ring].polygon;
    if (polygon != last && sweep.covers(polygon)) ++count;
    last = polygon;
  }
  return count;
}

}  // namespace

GridIndex GridIndex::build(const DrivableMap& map, const GridOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  auto progress = [&](const char* stage, double fraction) {
    if (options.progress) options.progress(stage, fraction);
  };
  if (map.polygons.empty()) throw MapError(map.report.file + ": the map has no drivable polygon to index");
  if (map.polygons.size() >= (std::size_t{1} << 31)) throw MapError(map.report.file + ": too many polygons");

  Flat flat;
  flat.outer_ring.reserve(map.polygons.size());
  for (std::size_t p = 0; p < map.polygons.size(); ++p) {
    const Polygon& polygon = map.polygons[p];
    const std::string where = map.report.file + ": " + (polygon.id.empty() ? "polygon " + std::to_string(p) : polygon.id);
    flat.outer_ring.push_back(static_cast<std::uint32_t>(flat.rings.size()));
    add_ring(flat, polygon.outer, static_cast<std::uint32_t>(p), false, where + " outer ring");
    for (std::size_t h = 0; h < polygon.holes.size(); ++h)
      add_ring(flat, polygon.holes[h], static_cast<std::uint32_t>(p), true, where + " hole " + std::to_string(h));
    if (flat.edges.size() > kMaxMapVertices)
      throw MapError(map.report.file + ": more than " + std::to_string(kMaxMapVertices) + " edges to index (the limit)");
  }
  if (flat.edges.empty()) throw MapError(map.report.file + ": the map has no edge to index");
  progress("shared edges", 0.0);
  mark_interior_edges(map, flat);

  auto impl = std::make_unique<Impl>();
  Impl& g = *impl;
  Box box;
  for (const FlatEdge& e : flat.edges) box.expand({e.ax, e.ay});
  lay_out_grid(box, flat.edges.size(), options, g);
  g.map_extent = box;
  progress("edges to cells", 0.1);
  const std::vector<std::uint64_t> pairs = edge_cell_pairs(flat, g);

  // Sweep: classify every cell; boundary cells get a run of records (in row-major order here).
  g.bx = (g.nx + detail::kBlockMask) >> detail::kBlockShift;
  g.by = (g.ny + detail::kBlockMask) >> detail::kBlockShift;
  g.blocks.assign(static_cast<std::size_t>(g.bx) * g.by, detail::Block{0, 0, 0, 0});
  std::vector<detail::Record> runs;
  std::vector<std::pair<std::uint64_t, std::uint64_t>> boundary;  // (block * 64 + bit, run start)
  SweepState sweep(flat, map.polygons.size());
  const std::uint64_t* p = pairs.data();
  const std::uint64_t* const end = pairs.data() + pairs.size();
  for (std::uint32_t j = 0; j < g.ny; ++j) {
    if ((j & 255) == 0) progress("classifying cells", 0.3 + 0.6 * j / g.ny);
    const double sy = g.corner_y[j];
    double previous_x = lo_x(g, 0);
    for (std::uint32_t i = 0; i < g.nx; ++i) {
      const std::size_t cell = static_cast<std::size_t>(j) * g.nx + i;
      const double sx = g.corner_x[i];
      const std::uint64_t* b = p;
      bool all_interior = true;
      for (; p != end && (*p >> 32) == cell; ++p) {
        const FlatEdge& e = flat.edges[static_cast<std::uint32_t>(*p)];
        all_interior = all_interior && e.interior;
        const int dw = detail::crossing_right(e.ax, e.ay, e.bx, e.by, sx, sy) -
                       detail::crossing_right(e.ax, e.ay, e.bx, e.by, previous_x, sy);
        if (dw != 0) sweep.add(e.ring, dw);
      }
      previous_x = sx;
      detail::Block& block = g.blocks[static_cast<std::size_t>(j >> detail::kBlockShift) * g.bx + (i >> detail::kBlockShift)];
      const std::uint32_t bit = ((j & detail::kBlockMask) << detail::kBlockShift) | (i & detail::kBlockMask);
      if (b == p) {
        if (sweep.covering() > 0) block.inside |= std::uint64_t{1} << bit;
      } else if (all_interior || sweep.covering() > local_covering(flat, sweep, b, p)) {
        block.inside |= std::uint64_t{1} << bit;  // shared edges only, or a polygon with no edge here covers it
      } else {
        block.boundary |= std::uint64_t{1} << bit;
        boundary.emplace_back((static_cast<std::uint64_t>(&block - g.blocks.data()) << 6) | bit, runs.size());
        add_boundary_run(flat, sweep, b, p, sx, sy, runs);
      }
    }
  }
  // Lay the runs out block by block, in bit order, so a query finds its run by skipping.
  progress("laying out", 0.9);
  std::sort(boundary.begin(), boundary.end());
  if (runs.size() >= (std::size_t{1} << 32)) throw MapError(map.report.file + ": too many boundary records");
  g.records.reserve(runs.size());
  g.run_starts.reserve(boundary.size());
  for (const auto& [key, start] : boundary) {
    detail::Block& block = g.blocks[key >> 6];
    if ((block.boundary & ((std::uint64_t{1} << (key & 63)) - 1)) == 0) block.first_run = g.run_starts.size();
    g.run_starts.push_back(static_cast<std::uint32_t>(g.records.size()));
    g.records.insert(g.records.end(), runs.begin() + start, runs.begin() + start + runs[start].cell.record_count);
  }
  progress("done", 1.0);
  g.stats.polygons = map.polygons.size();
  g.stats.edges = flat.edges.size();
  g.finish();
  g.stats.build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return GridIndex(std::move(impl));
}

}  // namespace catf::map
