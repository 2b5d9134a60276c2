// map_bench: catf GridIndex against GEOS (a prepared union, and an STRtree of prepared
// polygons) and brute-force exact predicates.
//
// For each map (the shared INTERACTION map, or --map files; the shared Argoverse 2 map tiled
// N x N by --tiled N; a generated lane network, and a 102 km² one with --city) it builds the
// index, times batch queries on uniform points and on trajectory points (one thread, warm-up
// then best of 3) and drivable_parallel, saves the index and times loading it back (mapped)
// with its first query, then answers the first --geos-points of each point set with both GEOS
// references and the first --brute-points with catf::map::drivable_exact, counting
// disagreements. One JSON line per map goes to stdout, progress to stderr. The qps of GEOS and
// brute force are on the uniform points; disagreement counts cover both point sets.
// Every polygon vertex is also queried (drivable by definition) with catf and GEOS.
// Exits 1 if brute force disagrees with catf anywhere, a vertex is not drivable, the loaded
// index answers differently, or drivable_parallel differs from the serial batch (the index
// claims to be exact).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <unistd.h>

#include "catf/map/error.h"
#include "catf/map/grid_index.h"
#include "catf/map/load.h"
#include "support/geos_reference.h"
#include "support/geos_strtree.h"
#include "support/lane_network.h"
#include "support/page_faults.h"
#include "support/tiled_map.h"
#include "support/workload.h"

namespace {

using catf::bench::Points;
using catf::map::DrivableMap;
using catf::map::GridIndex;

const char* const kSharedMap = "/work/shared/data/interaction/DR_USA_Intersection_EP0.osm";
// Tiled N x N by --tiled N: a real map of realistic road density at city size.
const char* const kSharedArgoverse =
    "/work/shared/data/argoverse2/log_map_archive_0a0a2bb7-c4f4-44cd-958a-9ee15cb34aca.json";

struct Options {
  std::vector<std::string> maps;
  std::vector<int> tiled;  // --tiled N: the shared Argoverse 2 map in N x N copies
  bool generated = true;
  bool city = false;  // --city: a generated network of about 100 km²
  std::size_t points = 10'000'000, geos_points = 1'000'000, brute_points = 2'000;
  unsigned threads = 2;
  std::uint64_t seed = 1;
  double cells_per_edge = catf::map::GridOptions{}.cells_per_edge;  // --cells-per-edge: the cell rule
};

using Clock = std::chrono::steady_clock;

double seconds(const std::function<void()>& f) {
  const auto start = Clock::now();
  f();
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Warm up once (page faults, caches), then the best of 3.
double best_of_3(const std::function<void()>& f) {
  f();
  double best = std::numeric_limits<double>::infinity();
  for (int r = 0; r < 3; ++r) best = std::min(best, seconds(f));
  return best;
}

// JSON values are written as they come; NaN becomes null.
class JsonLine {
 public:
  void add(const char* key, double v, const char* fmt = "%.0f") {
    char buf[64];
    if (std::isfinite(v)) std::snprintf(buf, sizeof buf, fmt, v);
    raw(key, std::isfinite(v) ? buf : "null");
  }
  void add(const char* key, std::size_t v) { raw(key, std::to_string(v)); }
  void add(const char* key, const std::string& s) {
    std::string q = "\"";
    for (char c : s) {
      if (c == '"' || c == '\\') q += '\\';
      if (static_cast<unsigned char>(c) < 0x20) continue;
      q += c;
    }
    raw(key, q + "\"");
  }
  void print() const {
    std::printf("{%s}\n", body_.c_str());
    std::fflush(stdout);
  }

 private:
  void raw(const char* key, const std::string& v) { body_ += (body_.empty() ? "\"" : ",\"") + std::string(key) + "\":" + v; }
  std::string body_;
};

// Compares `reference` with catf's answers on the first n points; prints the first few misses.
std::size_t count_disagreements(const char* what, const char* set, const Points& pts, std::size_t n,
                                const std::vector<std::uint8_t>& catf, const std::vector<std::uint8_t>& reference,
                                const DrivableMap& map) {
  std::size_t count = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (catf[i] == reference[i]) continue;
    if (++count <= 5)
      std::fprintf(stderr, "  disagreement vs %s (%s point %zu): x=%.17g y=%.17g catf=%d %s=%d exact=%d\n", what, set, i,
                   pts.xs[i], pts.ys[i], catf[i], what, reference[i],
                   catf::map::drivable_exact(map, pts.xs[i], pts.ys[i]) ? 1 : 0);
  }
  return count;
}

struct SavedLoad {
  std::size_t file_bytes = 0, mismatches = 0;
  double load_ms = NAN;  // GridIndex::load (mapped) and its first query
};

// Saves the index to a temporary file, times loading it back (the file in the page cache, as
// a service restarting finds it), and compares the loaded index's answers on n points.
SavedLoad save_and_load(const GridIndex& index, const Points& pts, std::size_t n, const std::vector<std::uint8_t>& expected) {
  SavedLoad r;
  const std::string path = (std::filesystem::temp_directory_path() / ("map_bench_" + std::to_string(::getpid()) + ".catfidx")).string();
  index.save(path);
  r.file_bytes = static_cast<std::size_t>(std::filesystem::file_size(path));
  std::uint8_t first = 0;
  std::optional<GridIndex> loaded;
  r.load_ms = 1e3 * seconds([&] {
    loaded.emplace(GridIndex::load(path));
    first = loaded->drivable(pts.xs[0], pts.ys[0]);
  });
  std::vector<std::uint8_t> out(n);
  loaded->drivable(pts.xs.data(), pts.ys.data(), n, out.data());
  out[0] = first;
  for (std::size_t i = 0; i < n; ++i) r.mismatches += out[i] != expected[i];
  std::filesystem::remove(path);
  return r;
}

std::size_t count_ones(const std::vector<std::uint8_t>& v) { return static_cast<std::size_t>(std::count(v.begin(), v.end(), 1)); }

// Returns the number of failures: brute-force disagreements, undrivable vertices, a parallel/serial mismatch.
std::size_t bench_map(const std::string& name, const DrivableMap& map, const Options& o) {
  std::fprintf(stderr, "[%s] %zu polygons, %zu vertices; building index\n", name.c_str(), map.polygons.size(),
               map.vertex_count());
  catf::map::GridOptions options;
  options.cells_per_edge = o.cells_per_edge;
  const double faults_before = catf::bench::page_faults();
  const GridIndex index = GridIndex::build(map, options);
  const double build_faults = catf::bench::page_faults() - faults_before;
  const catf::map::GridStats& st = index.stats();
  std::fprintf(stderr, "[%s] grid %zux%zu, cell %.3g m, %zu boundary cells, %.1f ms, %.1f MiB\n", name.c_str(), st.nx,
               st.ny, st.cell_size, st.boundary_cells, st.build_ms, st.bytes / 1048576.0);

  const std::size_t n = o.points;
  const catf::map::Box box = map.extent();
  const Points uni = catf::bench::uniform_points(box, n, o.seed * 2 + 1);
  const Points traj = catf::bench::trajectory_points(map, index, n, o.seed * 2 + 2);
  std::vector<std::uint8_t> out_uni(n), out_traj(n);

  std::fprintf(stderr, "[%s] timing catf on %zu points\n", name.c_str(), n);
  const double t_uni = best_of_3([&] { index.drivable(uni.xs.data(), uni.ys.data(), n, out_uni.data()); });
  const double t_traj = best_of_3([&] { index.drivable(traj.xs.data(), traj.ys.data(), n, out_traj.data()); });
  std::size_t failures = 0;
  double t_par;
  {
    std::vector<catf::map::Point> pts(n);
    for (std::size_t i = 0; i < n; ++i) pts[i] = {uni.xs[i], uni.ys[i]};
    std::vector<std::uint8_t> out_par(n);
    t_par = best_of_3([&] { index.drivable_parallel(pts.data(), n, out_par.data(), o.threads); });
    if (out_par != out_uni) {
      std::fprintf(stderr, "[%s] ERROR: drivable_parallel differs from the serial batch\n", name.c_str());
      ++failures;
    }
  }

  // GEOS on the first geos_points of each set.
  const std::size_t ng = std::min(n, o.geos_points);
  double geos_qps = NAN, geos_traj_qps = NAN, geos_build_ms = NAN, geos_invalid = NAN, geos_disagree = NAN;
  double geos_vertex_disagree = NAN;
  std::unique_ptr<catf::bench::GeosReference> geos;
  try {
    std::fprintf(stderr, "[%s] GEOS: union of %zu polygons\n", name.c_str(), map.polygons.size());
    geos = std::make_unique<catf::bench::GeosReference>(map);
    geos_build_ms = geos->union_ms + geos->prepare_ms;
    geos_invalid = static_cast<double>(geos->invalid_polygons);
    std::fprintf(stderr, "[%s] GEOS: union %.0f ms, prepare %.0f ms, %zu invalid polygons made valid; %zu points\n",
                 name.c_str(), geos->union_ms, geos->prepare_ms, geos->invalid_polygons, ng);
    std::vector<std::uint8_t> g_uni(ng), g_traj(ng);
    geos_qps = ng / seconds([&] { geos->covers(uni.xs.data(), uni.ys.data(), ng, g_uni.data()); });
    geos_traj_qps = ng / seconds([&] { geos->covers(traj.xs.data(), traj.ys.data(), ng, g_traj.data()); });
    geos_disagree = static_cast<double>(count_disagreements("geos", "uniform", uni, ng, out_uni, g_uni, map) +
                                        count_disagreements("geos", "trajectory", traj, ng, out_traj, g_traj, map));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "[%s] GEOS reference failed: %s\n", name.c_str(), e.what());
    geos.reset();
  }

  // GEOS again, each polygon prepared and found through an STRtree (no union).
  double strtree_qps = NAN, strtree_traj_qps = NAN, strtree_build_ms = NAN, strtree_disagree = NAN;
  try {
    std::fprintf(stderr, "[%s] GEOS: STRtree of %zu prepared polygons\n", name.c_str(), map.polygons.size());
    const catf::bench::GeosStrtreeReference tree(map);
    strtree_build_ms = tree.build_ms;
    std::vector<std::uint8_t> s_uni(ng), s_traj(ng);
    strtree_qps = ng / seconds([&] { tree.covers(uni.xs.data(), uni.ys.data(), ng, s_uni.data()); });
    strtree_traj_qps = ng / seconds([&] { tree.covers(traj.xs.data(), traj.ys.data(), ng, s_traj.data()); });
    strtree_disagree = static_cast<double>(count_disagreements("geos_strtree", "uniform", uni, ng, out_uni, s_uni, map) +
                                           count_disagreements("geos_strtree", "trajectory", traj, ng, out_traj, s_traj, map));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "[%s] GEOS STRtree reference failed: %s\n", name.c_str(), e.what());
  }

  const SavedLoad saved = save_and_load(index, uni, std::min<std::size_t>(n, 100'000), out_uni);
  if (saved.mismatches) {
    std::fprintf(stderr, "[%s] ERROR: the loaded index answers %zu points differently\n", name.c_str(), saved.mismatches);
    failures += saved.mismatches;
  }

  // Every polygon vertex lies on a ring, so it is drivable by definition: a free exactness check
  // on points exactly on the boundary, where GEOS's noded union may differ.
  Points verts;
  for (const auto& polygon : map.polygons) {
    for (const auto& p : polygon.outer) verts.xs.push_back(p.x), verts.ys.push_back(p.y);
    for (const auto& hole : polygon.holes)
      for (const auto& p : hole) verts.xs.push_back(p.x), verts.ys.push_back(p.y);
  }
  std::vector<std::uint8_t> out_verts(verts.size());
  index.drivable(verts.xs.data(), verts.ys.data(), verts.size(), out_verts.data());
  const std::size_t vertex_misses = verts.size() - count_ones(out_verts);
  if (vertex_misses) {
    std::fprintf(stderr, "[%s] ERROR: %zu polygon vertices answered not drivable\n", name.c_str(), vertex_misses);
    failures += vertex_misses;
  }
  if (geos) {
    const std::size_t nv = std::min(verts.size(), o.geos_points);
    std::vector<std::uint8_t> g_verts(nv);
    geos->covers(verts.xs.data(), verts.ys.data(), nv, g_verts.data());
    geos_vertex_disagree = static_cast<double>(count_disagreements("geos", "vertex", verts, nv, out_verts, g_verts, map));
  }

  // Brute force over every polygon on the first brute_points of each set.
  const std::size_t nb = std::min(n, o.brute_points);
  std::fprintf(stderr, "[%s] brute force on %zu points\n", name.c_str(), nb);
  std::vector<std::uint8_t> b_uni(nb), b_traj(nb);
  const double t_brute = seconds([&] {
    for (std::size_t i = 0; i < nb; ++i) b_uni[i] = catf::map::drivable_exact(map, uni.xs[i], uni.ys[i]);
  });
  for (std::size_t i = 0; i < nb; ++i) b_traj[i] = catf::map::drivable_exact(map, traj.xs[i], traj.ys[i]);
  const std::size_t brute_disagree = count_disagreements("bruteforce", "uniform", uni, nb, out_uni, b_uni, map) +
                                     count_disagreements("bruteforce", "trajectory", traj, nb, out_traj, b_traj, map);
  failures += brute_disagree;

  JsonLine j;
  j.add("map", name);
  j.add("points", n);
  j.add("catf_qps", n / t_uni);
  j.add("catf_traj_qps", n / t_traj);
  j.add("catf_parallel_qps", n / t_par);
  j.add("parallel_threads", static_cast<std::size_t>(o.threads));
  j.add("geos_prepared_qps", geos_qps);
  j.add("geos_traj_qps", geos_traj_qps);
  j.add("geos_points", ng);
  j.add("geos_build_ms", geos_build_ms, "%.1f");
  j.add("geos_invalid_polygons", geos_invalid);
  j.add("disagreements_vs_geos", geos_disagree);
  j.add("vertex_points", verts.size());
  j.add("catf_vertex_misses", vertex_misses);
  j.add("disagreements_vs_geos_on_vertices", geos_vertex_disagree);
  j.add("cgal_bruteforce_qps", nb / t_brute, "%.1f");
  j.add("brute_points", nb);
  j.add("disagreements_vs_bruteforce", brute_disagree);
  j.add("geos_strtree_qps", strtree_qps);
  j.add("geos_strtree_traj_qps", strtree_traj_qps);
  j.add("geos_strtree_build_ms", strtree_build_ms, "%.1f");
  j.add("disagreements_vs_geos_strtree", strtree_disagree);
  j.add("speedup_vs_geos", (n / t_uni) / geos_qps, "%.1f");
  j.add("build_ms", st.build_ms, "%.1f");
  j.add("build_page_faults", build_faults, "%.0f");
  j.add("index_bytes", st.bytes);
  j.add("file_bytes", saved.file_bytes);
  j.add("load_ms", saved.load_ms, "%.2f");
  j.add("tiles", st.tiles);
  j.add("blocks", st.blocks);
  j.add("polygons", st.polygons);
  j.add("vertices", map.vertex_count());
  j.add("edges", st.edges);
  j.add("cells", st.nx * st.ny);
  j.add("boundary_cells", st.boundary_cells);
  j.add("decided_subcells", st.decided_subcells);  // of boundary_cells x 16
  j.add("cell_size", st.cell_size, "%.6g");
  j.add("extent_km2", box.width() * box.height() / 1e6, "%.3f");
  j.add("uniform_drivable", n ? static_cast<double>(count_ones(out_uni)) / n : NAN, "%.4f");
  j.add("traj_drivable", n ? static_cast<double>(count_ones(out_traj)) / n : NAN, "%.4f");
  j.print();
  return failures;
}

std::string stem(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  std::string s = slash == std::string::npos ? path : path.substr(slash + 1);
  const std::size_t dot = s.find_last_of('.');
  return dot == std::string::npos || dot == 0 ? s : s.substr(0, dot);
}

[[noreturn]] void usage(int rc) {
  std::fprintf(rc ? stderr : stdout,
               "usage: map_bench [--map FILE]... [--tiled N]... [--city] [--no-generated] [--points N] [--geos-points N]\n"
               "                 [--brute-points N] [--threads N] [--seed N] [--cells-per-edge X] [--quick]\n"
               "  --quick: 200000 points, 20000 GEOS points, 500 brute-force points (explicit flags win)\n");
  std::exit(rc);
}

Options parse(int argc, char** argv) {
  Options o;
  std::optional<std::size_t> points, geos, brute;
  bool quick = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage(2);
      return argv[++i];
    };
    auto number = [&]() -> std::size_t {
      const std::string v = value();
      char* end = nullptr;
      const unsigned long long x = std::strtoull(v.c_str(), &end, 10);
      if (v.empty() || *end || v[0] == '-') usage(2);
      return static_cast<std::size_t>(x);
    };
    if (a == "--map") o.maps.push_back(value());
    else if (a == "--no-generated") o.generated = false;
    else if (a == "--city") o.city = true;
    else if (a == "--tiled") o.tiled.push_back(static_cast<int>(number()));
    else if (a == "--points") points = number();
    else if (a == "--geos-points") geos = number();
    else if (a == "--brute-points") brute = number();
    else if (a == "--threads") o.threads = static_cast<unsigned>(number());
    else if (a == "--seed") o.seed = number();
    else if (a == "--cells-per-edge") {
      const std::string v = value();
      char* end = nullptr;
      o.cells_per_edge = std::strtod(v.c_str(), &end);
      if (v.empty() || *end || !(o.cells_per_edge > 0.0)) usage(2);
    }
    else if (a == "--quick") quick = true;
    else if (a == "--help" || a == "-h") usage(0);
    else usage(2);
  }
  if (quick) o.points = 200'000, o.geos_points = 20'000, o.brute_points = 500;
  if (points) o.points = *points;
  if (geos) o.geos_points = *geos;
  if (brute) o.brute_points = *brute;
  if (o.points == 0) usage(2);
  if (o.maps.empty()) o.maps.push_back(kSharedMap);
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  std::size_t failures = 0;
  try {
    for (const std::string& path : o.maps) {
      DrivableMap map;
      try {
        map = catf::map::load_map(path);
      } catch (const catf::map::MapError& e) {
        std::fprintf(stderr, "skipping %s: %s\n", path.c_str(), e.what());
        continue;
      }
      failures += bench_map(stem(path), map, o);
    }
    for (int n : o.tiled) {
      if (n < 1 || n > 1000) usage(2);
      const DrivableMap tiled = catf::bench::tile_map(catf::map::load_map(kSharedArgoverse), n, n);
      failures += bench_map("argoverse2_tiled_" + std::to_string(n) + "x" + std::to_string(n), tiled, o);
    }
    if (o.generated) {
      catf::bench::LaneNetworkOptions lo;
      lo.seed = o.seed;
      const auto start = Clock::now();
      const DrivableMap map = catf::bench::make_lane_network(lo);
      std::fprintf(stderr, "generated lane network in %.0f ms\n",
                   std::chrono::duration<double, std::milli>(Clock::now() - start).count());
      failures += bench_map("generated_lane_network_seed" + std::to_string(o.seed), map, o);
    }
    if (o.city) {
      catf::bench::LaneNetworkOptions lo;
      lo.seed = o.seed;
      lo.size = 10100.0;  // 102 km²
      const DrivableMap map = catf::bench::make_lane_network(lo);
      failures += bench_map("generated_city_seed" + std::to_string(o.seed), map, o);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "map_bench: %s\n", e.what());
    return 1;
  }
  if (failures) std::fprintf(stderr, "map_bench: FAILED (%zu failures)\n", failures);
  return failures ? 1 : 0;
}
