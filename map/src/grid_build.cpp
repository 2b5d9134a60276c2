// Building the grid index: edges to cells, then one sweep per row of cell corners that carries
// every ring's winding number from left to right, classifying each cell on the way; each row of
// tiles is then stored as tile entries and, where mixed, blocks.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_2_algorithms.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "catf/map/error.h"
#include "grid_cell_size.h"
#include "grid_layout.h"
#include "predicates.h"

namespace catf::map {
namespace {

struct FlatEdge {
  double ax, ay, bx, by;
  std::uint32_t ring;
  std::uint32_t vertex;  // a's index in Flat::vertices; b follows it
  bool interior;         // both sides covered by simple polygons sharing this exact segment
};

struct FlatRing {
  std::uint32_t polygon;
  bool is_hole;
};

struct Flat {
  std::vector<FlatEdge> edges;  // numbered polygon by polygon, ring by ring, in ring order
  std::vector<Point> vertices;  // each ring without repeated vertices, its first again at the end
  std::vector<FlatRing> rings;
  std::vector<std::uint32_t> outer_ring;  // per polygon
};

// Edge k of a ring joins its vertices k and k + 1, so a ring's edges in a cell are a few chains
// of consecutive vertices. Repeated vertices are dropped: a zero-length edge bounds nothing.
void add_ring(Flat& flat, const Ring& ring, std::uint32_t polygon, bool is_hole, const std::string& where) {
  const auto ring_id = static_cast<std::uint32_t>(flat.rings.size());
  flat.rings.push_back({polygon, is_hole});
  const std::size_t first = flat.vertices.size();
  for (std::size_t k = 0; k < ring.size(); ++k) {
    const Point& a = ring[k];
    if (!std::isfinite(a.x) || !std::isfinite(a.y))
      throw MapError(where + ": vertex " + std::to_string(k) + " has a non-finite coordinate");
    if (flat.vertices.size() == first || !(flat.vertices.back() == a)) flat.vertices.push_back(a);
  }
  while (flat.vertices.size() > first + 1 && flat.vertices.back() == flat.vertices[first]) flat.vertices.pop_back();
  if (flat.vertices.size() < first + 2) {  // a single point: no edge
    flat.vertices.resize(first);
    return;
  }
  flat.vertices.push_back(flat.vertices[first]);
  for (std::size_t k = first; k + 1 < flat.vertices.size(); ++k) {
    const Point a = flat.vertices[k], b = flat.vertices[k + 1];
    flat.edges.push_back({a.x, a.y, b.x, b.y, ring_id, static_cast<std::uint32_t>(k), false});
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

double lo_x(const GridIndex::Impl& g, std::uint32_t i) { return (g.x0 + i * g.cell_size) - g.margin; }
double lo_y(const GridIndex::Impl& g, std::uint32_t j) { return (g.y0 + j * g.cell_size) - g.margin; }

std::uint32_t clamp_index(double f, std::uint32_t n) {
  if (!(f > 0.0)) return 0;
  if (f >= static_cast<double>(n - 1)) return n - 1;
  return static_cast<std::uint32_t>(f);
}

// Pairs are (cell << kEdgeBits | edge): cells up to 2^38, edges below kMaxMapVertices.
constexpr unsigned kEdgeBits = 26;
static_assert(kMaxMapVertices < (std::size_t{1} << kEdgeBits), "edge ids fit their bits");
std::uint64_t cell_of(std::uint64_t pair) { return pair >> kEdgeBits; }
std::uint32_t edge_of(std::uint64_t pair) { return static_cast<std::uint32_t>(pair & ((std::uint64_t{1} << kEdgeBits) - 1)); }

// A pair for every cell whose expanded rectangle the edge meets, sorted.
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
          pairs.push_back((static_cast<std::uint64_t>(j) * g.nx + i) << kEdgeBits | id);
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

// Rewrites the run at out[at] in the two-word form when it is one chain of one ring of one
// polygon whose base fits.
void compact_simple_run(std::vector<std::uint32_t>& out, std::size_t at) {
  if (out.size() - at != 5 || out[at] != 1 || (out[at + 1] & detail::kRingCountMask) != 1 || (out[at + 3] >> 1) != 1) return;
  const auto base = static_cast<std::int32_t>(out[at + 2]);
  if (base >= detail::kSimpleBaseLimit || base < -detail::kSimpleBaseLimit) return;
  const std::uint32_t polygon = out[at + 1], ring = out[at + 3], chain = out[at + 4];
  out[at] = detail::kSimpleRun | (polygon >> 31) << 30 | ((polygon >> 30) & 1) << 29 | (ring & 1) << 28 |
            (static_cast<std::uint32_t>(base) & ((std::uint32_t{1} << 28) - 1));
  out[at + 1] = chain;
  out.resize(at + 2);
}

// Appends the words of a boundary cell (grid_layout.h) whose local edges are pairs [b, e),
// with reference corner (sx, sy).
void add_boundary_run(const Flat& flat, const SweepState& sweep, const std::uint64_t* b, const std::uint64_t* e,
                      double sx, double sy, std::vector<std::uint32_t>& out) {
  const std::size_t cell_at = out.size();
  out.push_back(0);
  for (const std::uint64_t* p = b; p != e;) {
    const std::uint32_t polygon = flat.rings[flat.edges[edge_of(*p)].ring].polygon;
    const std::size_t polygon_at = out.size();
    out.push_back(0);
    std::uint32_t ring_count = 0;
    bool outer_local = false;
    int local_holes_nonzero = 0;
    while (p != e && flat.rings[flat.edges[edge_of(*p)].ring].polygon == polygon) {
      const std::uint32_t ring = flat.edges[edge_of(*p)].ring;
      const std::size_t ring_at = out.size();
      out.insert(out.end(), {0, 0});
      int base = sweep.winding(ring);
      std::uint32_t chains = 0, last_vertex = 0;
      for (; p != e && flat.edges[edge_of(*p)].ring == ring; ++p) {
        const FlatEdge& edge = flat.edges[edge_of(*p)];
        base -= detail::crossing_up(edge.ax, edge.ay, edge.bx, edge.by, sx, sy);
        const std::uint32_t edges_so_far = chains ? (out.back() >> detail::kChainShift) + 1 : 0;
        if (chains && edge.vertex == last_vertex + 1 && edges_so_far < detail::kMaxChainEdges) {
          out.back() += std::uint32_t{1} << detail::kChainShift;  // extends the chain
        } else {
          out.push_back(edge.vertex);
          ++chains;
        }
        last_vertex = edge.vertex;
      }
      out[ring_at] = static_cast<std::uint32_t>(base);
      out[ring_at + 1] = chains << 1 | (flat.rings[ring].is_hole ? 1u : 0u);
      if (flat.rings[ring].is_hole)
        local_holes_nonzero += sweep.winding(ring) != 0;
      else
        outer_local = true;
      ++ring_count;
    }
    const bool outer_winds = sweep.outer(polygon) != 0;
    const bool outer_inside = !outer_local && outer_winds;
    const bool can_cover = (outer_local || outer_winds) && sweep.holes_nonzero(polygon) == local_holes_nonzero;
    if (ring_count > detail::kRingCountMask) throw MapError("a polygon has too many rings in one cell");
    out[polygon_at] = ring_count | std::uint32_t{outer_inside} << 30 | std::uint32_t{can_cover} << 31;
    ++out[cell_at];
  }
  compact_simple_run(out, cell_at);
}

// The sub-cell states (grid_layout.h, RunStart) of boundary cell (i, j) with local edges [b, e)
// and run `run` (vertices as in `flat`). A sub-cell no edge meets (shared edges aside: the
// drivable area lies on both sides of them) is all inside or all outside: its centre says which.
std::uint32_t subcell_states(const Flat& flat, const GridIndex::Impl& g, std::uint32_t i, std::uint32_t j,
                             const std::uint64_t* b, const std::uint64_t* e, const std::uint32_t* run) {
  constexpr std::uint32_t S = detail::kSubcells;
  const double step = g.cell_size / S, lx = lo_x(g, i), ly = lo_y(g, j);
  // Sub-cell k's rectangle grown by the margin, kept inside the cell's (whose edges are [b, e)).
  auto lo = [&](double low, std::uint32_t k) { return low + k * step; };
  auto hi = [&](double low, std::uint32_t k, double top) { return std::min(top, low + (k + 1) * step + 2.0 * g.margin); };
  // The sub-cells an edge's bounding box [v0, v1] may reach, and more (the exact test decides).
  auto reach = [&](double low, double v, double extra) {
    return static_cast<std::uint32_t>(std::clamp(std::floor((v - low) / step) + extra, 0.0, S - 1.0));
  };
  std::uint32_t met = 0;
  for (const std::uint64_t* p = b; p != e; ++p) {
    const FlatEdge& edge = flat.edges[edge_of(*p)];
    if (edge.interior) continue;
    const std::uint32_t a0 = reach(lx, std::min(edge.ax, edge.bx), -2.0), a1 = reach(lx, std::max(edge.ax, edge.bx), 1.0);
    const std::uint32_t c0 = reach(ly, std::min(edge.ay, edge.by), -2.0), c1 = reach(ly, std::max(edge.ay, edge.by), 1.0);
    for (std::uint32_t c = c0; c <= c1; ++c)
      for (std::uint32_t a = a0; a <= a1; ++a) {
        const std::uint32_t k = c * S + a;
        if (!((met >> k) & 1) &&
            segment_meets_rect(edge, lo(lx, a), lo(ly, c), hi(lx, a, g.corner_x[i]), hi(ly, c, g.corner_y[j])))
          met |= std::uint32_t{1} << k;
      }
  }
  // Neighbouring free sub-cells' grown rectangles overlap, and no edge meets their union: they
  // share a state. So one exact answer per group of them, passed on to its neighbours.
  std::uint32_t states = 0, todo = ~met & 0xffffu;
  std::uint32_t stack[S * S];
  while (todo) {
    const std::uint32_t start = static_cast<std::uint32_t>(__builtin_ctz(todo));
    const double x = lx + g.margin + (start % S + 0.5) * step, y = ly + g.margin + (start / S + 0.5) * step;
    const std::uint32_t state = detail::run_answer(run, flat.vertices.data(), g.corner_x[i], x, y) ? 2u : 1u;
    std::size_t top = 0;
    stack[top++] = start;
    todo &= ~(std::uint32_t{1} << start);
    while (top) {
      const std::uint32_t k = stack[--top];
      states |= state << (2 * k);
      const std::uint32_t a = k % S, c = k / S;
      std::uint32_t near = 0;
      if (a > 0) near |= std::uint32_t{1} << (k - 1);
      if (a + 1 < S) near |= std::uint32_t{1} << (k + 1);
      if (c > 0) near |= std::uint32_t{1} << (k - S);
      if (c + 1 < S) near |= std::uint32_t{1} << (k + S);
      for (near &= todo; near; near &= near - 1) {
        const std::uint32_t m = static_cast<std::uint32_t>(__builtin_ctz(near));
        todo &= ~(std::uint32_t{1} << m);
        stack[top++] = m;
      }
    }
  }
  return states;
}

// Counts the polygons among the cell's local edges that cover the corner.
long local_covering(const Flat& flat, const SweepState& sweep, const std::uint64_t* b, const std::uint64_t* e) {
  long count = 0;
  std::uint32_t last = ~0u;
  for (const std::uint64_t* p = b; p != e; ++p) {
    const std::uint32_t polygon = flat.rings[flat.edges[edge_of(*p)].ring].polygon;
    if (polygon != last && sweep.covers(polygon)) ++count;
    last = polygon;
  }
  return count;
}

detail::BoundaryMeasure measure_boundary(const Flat& flat) {
  detail::BoundaryMeasure m;
  for (int all = 0; all < 2 && m.edges == 0; ++all)  // all edges only if every edge is shared
    for (const FlatEdge& e : flat.edges) {
      if (e.interior && !all) continue;
      const double dx = std::fabs(e.bx - e.ax), dy = std::fabs(e.by - e.ay);
      m.length += std::hypot(dx, dy);
      m.l1_length += dx + dy;
      ++m.edges;
    }
  return m;
}

// A boundary cell's run of words in the sweep's output, by tile * 64 + bit.
struct BoundaryRun {
  std::uint64_t key;
  std::size_t start, size;
  std::uint32_t subcells;
};

// Stores a finished row of tiles: all outside, all inside (only whole tiles), else a block.
// Tiles come in order, so a group's first block is the count of blocks when its first tile comes.
void flush_tile_row(const std::vector<detail::Block>& row, std::uint32_t tj, GridIndex::Impl& g) {
  for (std::uint32_t ti = 0; ti < g.bx; ++ti) {
    const detail::Block& b = row[ti];
    const bool whole = (ti + 1) * 8 <= g.nx && (tj + 1) * 8 <= g.ny;
    const std::size_t tile = static_cast<std::size_t>(tj) * g.bx + ti;
    detail::TileGroup& group = g.owned.groups[tile >> 6];
    if ((tile & 63) == 0) group.first_block = g.owned.blocks.size();
    const std::uint64_t mask = std::uint64_t{1} << (tile & 63);
    if (!b.boundary && whole && b.inside == ~std::uint64_t{0}) {
      group.inside |= mask;
    } else if (b.boundary || b.inside) {
      group.mixed |= mask;
      g.owned.blocks.push_back(b);
    }
  }
}

// Appends one row of tiles' runs block by block, in bit order, so a query finds its run by
// skipping. Row by row, so the sweep's buffers stay one row of tiles long.
void lay_out_runs(std::vector<BoundaryRun>& boundary, const std::vector<std::uint32_t>& runs, GridIndex::Impl& g) {
  std::sort(boundary.begin(), boundary.end(), [](const BoundaryRun& a, const BoundaryRun& b) { return a.key < b.key; });
  if (g.owned.words.size() + runs.size() >= (std::size_t{1} << 32)) throw MapError("too many boundary words");
  g.bind_owned();  // block_of reads the views
  for (const BoundaryRun& run : boundary) {
    bool inside;
    detail::Block& block = g.owned.blocks[static_cast<std::size_t>(g.block_of(run.key >> 6, inside) - g.blocks.data)];
    if ((block.boundary & ((std::uint64_t{1} << (run.key & 63)) - 1)) == 0) block.first_run = g.owned.run_starts.size();
    g.owned.run_starts.push_back({static_cast<std::uint32_t>(g.owned.words.size()), run.subcells});
    g.owned.words.insert(g.owned.words.end(), runs.begin() + run.start, runs.begin() + run.start + run.size);
  }
}

// Classifies every cell, row by row; boundary cells get a run of words.
template <typename Progress>
void sweep_cells(const Flat& flat, std::size_t polygons, const std::vector<std::uint64_t>& pairs, GridIndex::Impl& g,
                 Progress& progress) {
  g.owned.groups.assign((static_cast<std::size_t>(g.bx) * g.by + 63) / 64, detail::TileGroup{0, 0, 0});
  // Reserved from the cells with edges (an upper bound on boundary cells; the common run is 5
  // words): growing by doubling would touch, so zero, every page about twice.
  std::size_t cells_with_edges = 0;
  for (std::size_t k = 0; k < pairs.size(); ++k) cells_with_edges += k == 0 || cell_of(pairs[k]) != cell_of(pairs[k - 1]);
  g.owned.run_starts.reserve(cells_with_edges);
  g.owned.words.reserve(5 * cells_with_edges + cells_with_edges / 4);
  g.owned.blocks.reserve(std::min(cells_with_edges, static_cast<std::size_t>(g.bx) * g.by));
  std::vector<detail::Block> row(g.bx);
  std::vector<std::uint32_t> runs;
  std::vector<BoundaryRun> boundary;
  SweepState sweep(flat, polygons);
  const std::uint64_t* p = pairs.data();
  const std::uint64_t* const end = pairs.data() + pairs.size();
  for (std::uint32_t j = 0; j < g.ny; ++j) {
    if ((j & 255) == 0) progress("classifying cells", 0.3 + 0.6 * j / g.ny);
    if ((j & detail::kBlockMask) == 0) std::fill(row.begin(), row.end(), detail::Block{0, 0, 0, 0});
    const double sy = g.corner_y[j];
    double previous_x = lo_x(g, 0);
    for (std::uint32_t i = 0; i < g.nx; ++i) {
      const std::uint64_t cell = static_cast<std::uint64_t>(j) * g.nx + i;
      const double sx = g.corner_x[i];
      const std::uint64_t* b = p;
      bool all_interior = true;
      for (; p != end && cell_of(*p) == cell; ++p) {
        const FlatEdge& e = flat.edges[edge_of(*p)];
        all_interior = all_interior && e.interior;
        const int dw = detail::crossing_right(e.ax, e.ay, e.bx, e.by, sx, sy) -
                       detail::crossing_right(e.ax, e.ay, e.bx, e.by, previous_x, sy);
        if (dw != 0) sweep.add(e.ring, dw);
      }
      previous_x = sx;
      detail::Block& block = row[i >> detail::kBlockShift];
      const std::uint32_t bit = ((j & detail::kBlockMask) << detail::kBlockShift) | (i & detail::kBlockMask);
      if (b == p) {
        if (sweep.covering() > 0) block.inside |= std::uint64_t{1} << bit;
      } else if (all_interior || sweep.covering() > local_covering(flat, sweep, b, p)) {
        block.inside |= std::uint64_t{1} << bit;  // shared edges only, or a polygon with no edge here covers it
      } else {
        block.boundary |= std::uint64_t{1} << bit;
        const std::size_t tile = static_cast<std::size_t>(j >> detail::kBlockShift) * g.bx + (i >> detail::kBlockShift);
        boundary.push_back({static_cast<std::uint64_t>(tile) << 6 | bit, runs.size(), 0, 0});
        add_boundary_run(flat, sweep, b, p, sx, sy, runs);
        boundary.back().size = runs.size() - boundary.back().start;
        boundary.back().subcells = subcell_states(flat, g, i, j, b, p, runs.data() + boundary.back().start);
      }
    }
    if ((j & detail::kBlockMask) == detail::kBlockMask || j + 1 == g.ny) {
      flush_tile_row(row, j >> detail::kBlockShift, g);
      lay_out_runs(boundary, runs, g);
      boundary.clear();
      runs.clear();
    }
  }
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
  if (flat.vertices.size() > detail::kChainVertexMask) throw MapError(map.report.file + ": too many vertices to index");
  progress("shared edges", 0.0);
  mark_interior_edges(map, flat);

  auto impl = std::make_unique<Impl>();
  Impl& g = *impl;
  Box box;
  for (const FlatEdge& e : flat.edges) box.expand({e.ax, e.ay});
  detail::lay_out_grid(box, measure_boundary(flat), options, g);
  g.map_extent = box;
  progress("edges to cells", 0.1);
  const std::vector<std::uint64_t> pairs = edge_cell_pairs(flat, g);
  sweep_cells(flat, map.polygons.size(), pairs, g, progress);
  progress("laying out", 0.9);
  g.owned.vertices.assign(flat.vertices.begin(), flat.vertices.end());
  g.bind_owned();
  progress("done", 1.0);
  g.stats.polygons = map.polygons.size();
  g.stats.edges = flat.edges.size();
  g.stats.boundary_edge_refs = g.count_edge_refs();
  g.finish();
  g.stats.build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return GridIndex(std::move(impl));
}

}  // namespace catf::map
