// catf.load_map, catf.Map (with its polygons as read-only numpy views) and catf.GridIndex.
#include <pybind11/stl.h>

#include <cmath>
#include <optional>
#include <string>
#include <utility>

#include "arrays.h"
#include "bindings.h"
#include "catf/map/grid_index.h"
#include "catf/map/load.h"
#include "guards.h"

namespace catf::python {

namespace {

using map::DrivableMap;
using map::GridIndex;
using map::Polygon;

DrivableMap load(const std::string& path, const std::optional<std::string>& format,
                 const std::optional<std::pair<double, double>>& origin, bool lenient) {
  map::LoadOptions options;
  if (format) options.format = map::parse_format(*format);
  if (origin) {
    options.origin_lat = origin->first;
    options.origin_lon = origin->second;
    options.origin_set = true;
  }
  options.lenient = lenient;
  DrivableMap loaded;
  {
    py::gil_scoped_release release;
    loaded = map::load_map(checked_path(path), options);
  }
  // What the CLI prints as "warning: ..." becomes a Python warning.
  const py::object warn = py::module_::import("warnings").attr("warn");
  for (const std::string& w : loaded.report.warnings) warn(w, py::module_::import("builtins").attr("UserWarning"), 2);
  return loaded;
}

py::tuple box_tuple(const map::Box& b) { return py::make_tuple(b.min_x, b.min_y, b.max_x, b.max_y); }

// A ring as an (n, 2) view into the map's memory; `owner` keeps the map alive.
py::array ring_view(const map::Ring& ring, const py::handle& owner) {
  return read_only_view(ring.empty() ? nullptr : &ring[0].x, {static_cast<py::ssize_t>(ring.size()), 2}, owner);
}

void bind_polygon(py::module_& m) {
  py::class_<Polygon>(m, "Polygon", "One drivable polygon of a Map: an outer ring and holes (nonzero rule).")
      .def_property_readonly(
          "outer", [](py::object self) { return ring_view(self.cast<const Polygon&>().outer, self); },
          "The outer ring, an (n, 2) float64 read-only view in map metres (stored open: the closing edge "
          "from the last vertex to the first is implied).")
      .def_property_readonly(
          "holes",
          [](py::object self) {
            py::list out;
            for (const map::Ring& h : self.cast<const Polygon&>().holes) out.append(ring_view(h, self));
            return out;
          },
          "The holes, a list of (n, 2) read-only views.")
      .def_property_readonly(
          "id", [](const Polygon& p) { return p.id; }, "Where the polygon came from, e.g. 'lanelet 30001'.")
      .def("__repr__", [](const Polygon& p) {
        return "<catf.Polygon '" + p.id + "': " + std::to_string(p.outer.size()) + " vertices, " +
               std::to_string(p.holes.size()) + " holes>";
      });
}

void bind_map_class(py::module_& m) {
  py::class_<DrivableMap>(m, "Map", "A drivable map as loaded by catf.load_map: polygons and a load report.")
      .def_property_readonly(
          "polygons",
          [](py::object self) {
            py::list out;
            for (const Polygon& p : self.cast<const DrivableMap&>().polygons)
              out.append(py::cast(&p, py::return_value_policy::reference_internal, self));
            return out;
          },
          "The drivable polygons (catf.Polygon), in the order loaded; each keeps the map alive.")
      .def_property_readonly(
          "extent", [](const DrivableMap& d) { return box_tuple(d.extent()); },
          "(min_x, min_y, max_x, max_y): the bounding box of the drivable polygons, metres.")
      .def_property_readonly(
          "skipped", [](const DrivableMap& d) { return d.report.skipped; },
          "One line per element the loader did not turn into a polygon, saying why.")
      .def_property_readonly(
          "warnings", [](const DrivableMap& d) { return d.report.warnings; },
          "Problems tolerated while loading (also issued as Python warnings by load_map).")
      .def_property_readonly(
          "format", [](const DrivableMap& d) { return d.report.format; },
          "The format read: 'lanelet2', 'argoverse2', 'commonroad' or 'geojson'.")
      .def_property_readonly(
          "path", [](const DrivableMap& d) { return d.report.file; }, "The file read.")
      .def_property_readonly("vertices", &DrivableMap::vertex_count, "Vertices over all rings.")
      .def("__len__", [](const DrivableMap& d) { return d.polygons.size(); })
      .def("__repr__", [](const DrivableMap& d) {
        return "<catf.Map " + d.report.format + " '" + d.report.file + "': " + std::to_string(d.polygons.size()) +
               " polygons, " + std::to_string(d.report.skipped.size()) + " skipped>";
      });
}

// Queries [0, n) by query(begin, count) with the GIL released, then refuses the first point that
// is not finite (the index answers those "not drivable"; catf query refuses them). On one thread
// it goes in chunks that stay in cache, checking each right after its query: a second pass over a
// big array from memory would cost a third of the query.
template <class Query, class FirstBad>
void query_finite(std::size_t n, unsigned threads, const Query& query, const FirstBad& first_bad, const char* name) {
  constexpr std::size_t kChunk = 1 << 13;  // 128 KiB of points
  std::size_t bad = n;
  {
    py::gil_scoped_release release;
    if (threads != 1) {
      query(0, n);
      bad = first_bad(0, n);
    } else {
      for (std::size_t begin = 0; begin < n && bad == n; begin += kChunk) {
        const std::size_t count = std::min(kChunk, n - begin);
        query(begin, count);
        if (const std::size_t b = first_bad(begin, count); b != begin + count) bad = b;
      }
    }
  }
  if (bad != n)
    throw py::value_error(std::string(name) + ": point " + std::to_string(bad) +
                          " is not finite (nan or inf): catf needs finite coordinates");
}

py::object answer(py::array_t<bool>& out) {
  if (out.ndim() == 0) return py::bool_(*out.data());
  return std::move(out);
}

// drivable_parallel on one thread is the plain batch query, so both paths call it.
py::object drivable_xy(const GridIndex& index, const py::handle& points, unsigned threads) {
  const Doubles xy = as_doubles(points, "points");
  if (xy.ndim() < 1 || xy.shape(xy.ndim() - 1) != 2)
    throw py::value_error("points must have shape (N, 2) (or (..., 2)), got " + shape_text(xy) +
                          "; give x and y as two arrays for separate coordinates");
  py::array_t<bool> out = bool_array(std::vector<py::ssize_t>(xy.shape(), xy.shape() + xy.ndim() - 1));
  const map::Point* p = as_points(xy);
  std::uint8_t* o = bytes_of(out);
  query_finite(
      static_cast<std::size_t>(xy.size() / 2), threads,
      [&](std::size_t begin, std::size_t count) { index.drivable_parallel(p + begin, count, o + begin, threads); },
      [&](std::size_t begin, std::size_t count) { return begin + first_non_finite(&p[begin].x, 2 * count) / 2; },
      "points");
  return answer(out);
}

py::object drivable_x_y(const GridIndex& index, const py::handle& x_in, const py::handle& y_in, unsigned threads) {
  const Doubles x = as_doubles(x_in, "x"), y = as_doubles(y_in, "y");
  if (shape_text(x) != shape_text(y))
    throw py::value_error("x and y must have the same shape, got " + shape_text(x) + " and " + shape_text(y));
  py::array_t<bool> out = bool_array(std::vector<py::ssize_t>(x.shape(), x.shape() + x.ndim()));
  const double *xs = x.data(), *ys = y.data();
  std::uint8_t* o = bytes_of(out);
  query_finite(
      static_cast<std::size_t>(x.size()), threads,
      [&](std::size_t begin, std::size_t count) {
        index.drivable_parallel(xs + begin, ys + begin, count, o + begin, threads);
      },
      [&](std::size_t begin, std::size_t count) {
        return begin + std::min(first_non_finite(xs + begin, count), first_non_finite(ys + begin, count));
      },
      "x, y");
  return answer(out);
}

py::dict stats_dict(const GridIndex& index) {
  const map::GridStats& s = index.stats();
  py::dict d;
  d["nx"] = s.nx;
  d["ny"] = s.ny;
  d["cell_size"] = s.cell_size;
  d["cells"] = s.nx * s.ny;
  d["inside"] = s.inside_cells;
  d["outside"] = s.outside_cells;
  d["boundary"] = s.boundary_cells;
  d["boundary_edge_refs"] = s.boundary_edge_refs;
  d["polygons"] = s.polygons;
  d["edges"] = s.edges;
  d["index_bytes"] = s.bytes;
  d["build_ms"] = s.build_ms;
  d["extent"] = box_tuple(s.map_extent);
  return d;
}

constexpr const char* kDrivableDoc = R"(drivable(points, y=None, *, threads=1)

Is each point drivable? Exact: the answer equals the closed union of the map's polygons.

    index.drivable(xy)        # xy: (N, 2) float64 (or any (..., 2)) -> (N,) bool
    index.drivable(x, y)      # x, y: arrays of one shape -> bool array of that shape
    index.drivable(1.0, 2.0)  # -> bool

float64 C-contiguous arrays are read in place (no copy); other numeric dtypes or strided views
are converted once. threads: 1 (default) queries on the calling thread, N splits the batch over
N threads, 0 uses every core; the GIL is released meanwhile. Raises ValueError for a wrong shape
or a point that is not finite (nan, inf), TypeError for a non-numeric dtype.)";

void bind_grid_index(py::module_& m) {
  py::class_<GridIndex>(m, "GridIndex",
                        "The exact grid index of a map: answers 'is this point drivable?' for batches of points. "
                        "Immutable, so any number of threads may query it.")
      .def_static(
          "build",
          [](const DrivableMap& map, std::optional<double> cell_size) {
            map::GridOptions options;
            if (cell_size) {
              if (!(*cell_size > 0.0) || !std::isfinite(*cell_size))
                throw py::value_error("cell_size must be positive");
              options.cell_size = *cell_size;
            }
            py::gil_scoped_release release;
            return GridIndex::build(map, options);
          },
          py::arg("map"), py::arg("cell_size") = py::none(),
          "build(map, cell_size=None) -> GridIndex\n\nBuilds the index of a catf.Map. cell_size: the cell edge in "
          "metres; None picks it from the map's edge count (docs/design.md, 'Cell size').")
      .def_static(
          "load",
          [](const std::string& path) {
            checked_path(path);
            py::gil_scoped_release release;
            return GridIndex::load(path);
          },
          py::arg("path"),
          "load(path) -> GridIndex\n\nLoads an index saved by GridIndex.save or `catf index`; raises catf.MapError "
          "naming the file on a bad magic, version, size or checksum.")
      .def(
          "save",
          [](const GridIndex& index, const std::string& path) {
            checked_path(path);
            py::gil_scoped_release release;
            index.save(path);
          },
          py::arg("path"), "save(path)\n\nWrites the index atomically (a temporary file, then rename).")
      .def(
          "drivable",
          [](const GridIndex& index, const py::object& points, const py::object& y, unsigned threads) {
            return y.is_none() ? drivable_xy(index, points, threads) : drivable_x_y(index, points, y, threads);
          },
          py::arg("points"), py::arg("y") = py::none(), py::kw_only(), py::arg("threads") = 1, kDrivableDoc)
      .def_property_readonly("stats", &stats_dict,
                             "The grid: nx, ny, cell_size, cells, inside, outside, boundary, boundary_edge_refs, "
                             "polygons, edges, index_bytes, build_ms and extent (the map's, as in Map.extent).")
      .def_property_readonly(
          "extent", [](const GridIndex& i) { return box_tuple(i.stats().map_extent); },
          "(min_x, min_y, max_x, max_y) of the map's drivable polygons: points beyond count as outside the map.")
      .def("__repr__", [](const GridIndex& i) {
        const map::GridStats& s = i.stats();
        return "<catf.GridIndex " + std::to_string(s.nx) + "x" + std::to_string(s.ny) + " cells of " +
               std::to_string(s.cell_size) + " m, " + std::to_string(s.polygons) + " polygons>";
      });
}

}  // namespace

void bind_map(py::module_& m) {
  m.def("load_map", &load, py::arg("path"), py::arg("format") = py::none(), py::arg("origin") = py::none(),
        py::arg("lenient") = false,
        R"(load_map(path, format=None, origin=None, lenient=False) -> Map

Loads a drivable map: Lanelet2 OSM, Argoverse 2 JSON, CommonRoad XML or GeoJSON (gzip too).
format: 'lanelet2' ('osm'), 'argoverse2' ('av2'), 'commonroad' or 'geojson'; None detects it
from the name and content. origin: (lat, lon) of the local frame for maps in latitude/longitude
(Lanelet2; GeoJSON in degrees), default (0, 0) as INTERACTION uses. lenient: skip malformed
elements (listed in Map.skipped) instead of failing. Raises catf.MapError naming the file and
the element, as `catf map-info` does.)");
  bind_polygon(m);
  bind_map_class(m);
  bind_grid_index(m);
  made_only_by(m.attr("Polygon"), "Map.polygons");
  made_only_by(m.attr("Map"), "catf.load_map");
  made_only_by(m.attr("GridIndex"), "GridIndex.build or GridIndex.load");
}

}  // namespace catf::python
