// The OctoMap obstacle layer: occupied voxels in a height band, projected to a 2D column grid.
#include "catf/feasibility/obstacles.h"
#include "catf/common/file_io.h"

#include <octomap/OcTree.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <unistd.h>

namespace catf::feasibility {

struct ObstacleLayer::Impl {
  ObstacleStats stats;
  double r = 0.0;                      // column edge
  long long gx0 = 0, gy0 = 0;          // global index of column (0, 0): spans [gx0 r, (gx0 + 1) r]
  std::size_t nx = 0, ny = 0;
  std::vector<std::uint8_t> occupied;  // nx x ny, row-major in y
  // Summed-area table of occupied counts over tiles of kTile x kTile columns, (tnx + 1) x (tny + 1).
  static constexpr std::size_t kTile = 8;
  std::size_t tnx = 0, tny = 0;
  std::vector<std::uint32_t> sat;

  std::uint32_t tile_sum(std::size_t tx0, std::size_t ty0, std::size_t tx1, std::size_t ty1) const {
    const std::size_t w = tnx + 1;  // inclusive tile ranges
    return sat[(ty1 + 1) * w + tx1 + 1] - sat[ty0 * w + tx1 + 1] - sat[(ty1 + 1) * w + tx0] + sat[ty0 * w + tx0];
  }

  bool collides(double px, double py, double heading, const Footprint& fp) const {
    if (nx == 0 || !std::isfinite(px) || !std::isfinite(py)) return false;
    const bool point = fp.is_point();
    const double hl = point ? 0.0 : 0.5 * std::max(fp.length, 0.0);
    const double hw = point ? 0.0 : 0.5 * std::max(fp.width, 0.0);
    const double c = std::isfinite(heading) ? std::cos(heading) : 1.0;
    const double s = std::isfinite(heading) ? std::sin(heading) : 0.0;
    const double ex = std::fabs(c) * hl + std::fabs(s) * hw;
    const double ey = std::fabs(s) * hl + std::fabs(c) * hw;
    // Columns whose closed square meets the footprint's bounding box.
    const double xi0 = std::ceil((px - ex) / r) - 1.0, xi1 = std::floor((px + ex) / r);
    const double yi0 = std::ceil((py - ey) / r) - 1.0, yi1 = std::floor((py + ey) / r);
    const double lo_x = std::max(xi0 - static_cast<double>(gx0), 0.0);
    const double hi_x = std::min(xi1 - static_cast<double>(gx0), static_cast<double>(nx) - 1.0);
    const double lo_y = std::max(yi0 - static_cast<double>(gy0), 0.0);
    const double hi_y = std::min(yi1 - static_cast<double>(gy0), static_cast<double>(ny) - 1.0);
    if (lo_x > hi_x || lo_y > hi_y) return false;
    const std::size_t i0 = static_cast<std::size_t>(lo_x), i1 = static_cast<std::size_t>(hi_x);
    const std::size_t j0 = static_cast<std::size_t>(lo_y), j1 = static_cast<std::size_t>(hi_y);
    if (tile_sum(i0 / kTile, j0 / kTile, i1 / kTile, j1 / kTile) == 0) return false;
    const double half = 0.5 * r;
    const double ru = half * (std::fabs(c) + std::fabs(s));  // a column's radius on either footprint axis
    for (std::size_t j = j0; j <= j1; ++j) {
      const std::uint8_t* row = occupied.data() + j * nx;
      for (std::size_t i = i0; i <= i1; ++i) {
        if (!row[i]) continue;
        if (point) return true;  // the range holds exactly the columns containing the point
        // Separating axes: the column's (done by the range) and the footprint's two.
        const double bx = (static_cast<double>(gx0 + static_cast<long long>(i)) + 0.5) * r - px;
        const double by = (static_cast<double>(gy0 + static_cast<long long>(j)) + 0.5) * r - py;
        if (std::fabs(bx * c + by * s) <= hl + ru && std::fabs(-bx * s + by * c) <= hw + ru) return true;
      }
    }
    return false;
  }
};

ObstacleLayer::ObstacleLayer() : impl_(std::make_unique<Impl>()) {}
ObstacleLayer::ObstacleLayer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ObstacleLayer::ObstacleLayer(ObstacleLayer&&) noexcept = default;
ObstacleLayer& ObstacleLayer::operator=(ObstacleLayer&&) noexcept = default;
ObstacleLayer::~ObstacleLayer() = default;

const ObstacleStats& ObstacleLayer::stats() const { return impl_->stats; }

bool ObstacleLayer::collides(const Point& p, double heading, const Footprint& footprint) const {
  return impl_->collides(p.x, p.y, heading, footprint);
}

void ObstacleLayer::collides(const Point* points, const double* headings, std::size_t n, const Footprint& footprint,
                             std::uint8_t* out) const {
  for (std::size_t i = 0; i < n; ++i)
    out[i] = impl_->collides(points[i].x, points[i].y, headings ? headings[i] : 0.0, footprint) ? 1 : 0;
}

namespace {

// One line of the text header into `line` (without its end); false at the end of the file. A
// header line is short: a longer one (a file that is not OctoMap's, /dev/zero) is refused
// instead of read into memory whole.
bool header_line(std::istream& in, std::string& line, const std::string& path, int number) {
  constexpr std::size_t kMaxLine = 4096;
  line.clear();
  for (int c; (c = in.get()) != std::char_traits<char>::eof();) {
    if (c == '\n') break;
    if (line.size() == kMaxLine)
      throw FeasibilityError(path + ": line " + std::to_string(number) + ": longer than " + std::to_string(kMaxLine) +
                             " bytes: not an OctoMap header");
    line.push_back(static_cast<char>(c));
  }
  if (!line.empty() && line.back() == '\r') line.pop_back();
  return in || !line.empty();
}

// Reads the header itself and then only the node data, so the common failures become one clear
// error and OctoMap's own chatter on stderr (its readBinary/read print progress) stays out.
std::unique_ptr<octomap::OcTree> read_octree(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FeasibilityError(path + ": cannot open the obstacle map");
  std::string line, id;
  header_line(in, line, path, 1);
  const bool binary = line.rfind("# Octomap OcTree binary file", 0) == 0;
  const bool full = line.rfind("# Octomap OcTree file", 0) == 0;
  if (!binary && !full)
    throw FeasibilityError(path + ": line 1: not an OctoMap file (expected '# Octomap OcTree binary file' (.bt) or "
                                  "'# Octomap OcTree file' (.ot))");
  double res = 0.0;
  long long size = -1;
  bool data = false;
  for (int number = 2; !data && header_line(in, line, path, number); ++number) {
    if (number > 1000) throw FeasibilityError(path + ": no 'data' line in the first 1000: not an OctoMap header");
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::string token;
    fields >> token;
    if (token == "id") {
      fields >> id;
    } else if (token == "size") {
      if (!(fields >> size) || size < 0) throw FeasibilityError(path + ": line " + std::to_string(number) + ": bad size");
    } else if (token == "res") {
      if (!(fields >> res) || !(res > 0.0) || !std::isfinite(res))
        throw FeasibilityError(path + ": line " + std::to_string(number) + ": the resolution must be positive");
    } else if (token == "data") {
      data = true;
    } else {
      throw FeasibilityError(path + ": line " + std::to_string(number) + ": unknown header entry '" + token + "'");
    }
  }
  if (!data) throw FeasibilityError(path + ": the octree header has no 'data' line");
  if (id != "OcTree")
    throw FeasibilityError(path + ": the octree type is '" + id + "'; only OctoMap's OcTree is supported");
  if (size < 0 || res <= 0.0) throw FeasibilityError(path + ": the octree header lacks its size or resolution");
  auto tree = std::make_unique<octomap::OcTree>(res);
  if (size > 0) {
    if (binary)
      tree->readBinaryData(in);
    else
      tree->readData(in);
  }
  if (in.bad() || (size > 0 && in.fail()) || static_cast<long long>(tree->size()) != size)
    throw FeasibilityError(path + ": the octree data is truncated or corrupt (" + std::to_string(tree->size()) +
                           " nodes read, " + std::to_string(size) + " expected)");
  return tree;
}

}  // namespace

ObstacleLayer ObstacleLayer::load(const std::string& path, const ObstacleOptions& options) {
  if (!std::isfinite(options.ground_z) || !std::isfinite(options.z_min) || !std::isfinite(options.z_max) ||
      !(options.z_min < options.z_max))
    throw FeasibilityError(path + ": the obstacle height band needs finite z_min < z_max");
  const std::unique_ptr<octomap::OcTree> tree = read_octree(path);
  auto impl = std::make_unique<Impl>();
  Impl& m = *impl;
  m.r = tree->getResolution();
  if (!(m.r > 0.0) || !std::isfinite(m.r)) throw FeasibilityError(path + ": the octree's resolution is not positive");
  m.stats.resolution = m.r;
  const double band_lo = options.ground_z + options.z_min, band_hi = options.ground_z + options.z_max;

  struct Span {
    long long x0, x1, y0, y1;  // global column indices, half-open
  };
  std::vector<Span> spans;
  long long gx0 = std::numeric_limits<long long>::max(), gy0 = gx0;
  long long gx1 = std::numeric_limits<long long>::min(), gy1 = gx1;
  for (auto it = tree->begin_leafs(), end = tree->end_leafs(); it != end; ++it) {
    if (!tree->isNodeOccupied(*it)) continue;
    ++m.stats.leaves;
    const double size = it.getSize(), half = 0.5 * size;
    const octomap::point3d c = it.getCoordinate();
    if (!(c.z() - half < band_hi && c.z() + half > band_lo)) continue;
    ++m.stats.voxels_in_band;
    // Voxel faces lie on multiples of the resolution.
    Span s{std::llround((c.x() - half) / m.r), std::llround((c.x() + half) / m.r), std::llround((c.y() - half) / m.r),
           std::llround((c.y() + half) / m.r)};
    if (s.x1 <= s.x0) s.x1 = s.x0 + 1;
    if (s.y1 <= s.y0) s.y1 = s.y0 + 1;
    gx0 = std::min(gx0, s.x0);
    gy0 = std::min(gy0, s.y0);
    gx1 = std::max(gx1, s.x1);
    gy1 = std::max(gy1, s.y1);
    spans.push_back(s);
  }
  if (!spans.empty()) {
    const double columns = static_cast<double>(gx1 - gx0) * static_cast<double>(gy1 - gy0);
    if (columns > static_cast<double>(options.max_columns))
      throw FeasibilityError(path + ": the obstacles span " + std::to_string(gx1 - gx0) + " x " +
                             std::to_string(gy1 - gy0) + " columns of " + std::to_string(m.r) +
                             " m, more than the limit of " + std::to_string(options.max_columns) +
                             " (use a coarser octree or raise the limit)");
    m.gx0 = gx0;
    m.gy0 = gy0;
    m.nx = static_cast<std::size_t>(gx1 - gx0);
    m.ny = static_cast<std::size_t>(gy1 - gy0);
    m.occupied.assign(m.nx * m.ny, 0);
    for (const Span& s : spans)
      for (long long j = s.y0; j < s.y1; ++j)
        for (long long i = s.x0; i < s.x1; ++i) m.occupied[static_cast<std::size_t>(j - gy0) * m.nx + (i - gx0)] = 1;
    m.tnx = (m.nx + Impl::kTile - 1) / Impl::kTile;
    m.tny = (m.ny + Impl::kTile - 1) / Impl::kTile;
    std::vector<std::uint32_t> tiles(m.tnx * m.tny, 0);
    for (std::size_t j = 0; j < m.ny; ++j)
      for (std::size_t i = 0; i < m.nx; ++i)
        if (m.occupied[j * m.nx + i]) {
          ++tiles[(j / Impl::kTile) * m.tnx + i / Impl::kTile];
          ++m.stats.columns;
        }
    const std::size_t w = m.tnx + 1;
    m.sat.assign(w * (m.tny + 1), 0);
    for (std::size_t j = 0; j < m.tny; ++j)
      for (std::size_t i = 0; i < m.tnx; ++i)
        m.sat[(j + 1) * w + i + 1] = tiles[j * m.tnx + i] + m.sat[j * w + i + 1] + m.sat[(j + 1) * w + i] - m.sat[j * w + i];
    m.stats.nx = m.nx;
    m.stats.ny = m.ny;
    m.stats.extent = map::Box{gx0 * m.r, gy0 * m.r, gx1 * m.r, gy1 * m.r};
  }
  return ObstacleLayer(std::move(impl));
}

void write_point_octree(const std::vector<Point3>& points, double resolution, const std::string& path) {
  if (!(resolution > 0.0) || !std::isfinite(resolution))
    throw FeasibilityError(path + ": the octree resolution must be positive");
  octomap::OcTree tree(resolution);
  for (const Point3& p : points) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      throw FeasibilityError(path + ": a point of the cloud is not finite");
    tree.updateNode(octomap::point3d(static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z)), true);
  }
  tree.updateInnerOccupancy();
  const bool full = path.size() >= 3 && path.compare(path.size() - 3, 3, ".ot") == 0;
  std::ostringstream out(std::ios::binary);
  bool ok = false;
  if (full) {
    ok = tree.write(out);
  } else {
    // OcTree::writeBinary's own header, without its progress chatter on stderr.
    tree.toMaxLikelihood();
    tree.prune();
    out << "# Octomap OcTree binary file\n# written by catf::feasibility::write_point_octree\n";
    out.precision(17);
    out << "id " << tree.getTreeType() << "\nsize " << tree.size() << "\nres " << tree.getResolution() << "\ndata\n";
    tree.writeBinaryData(out);
    ok = out.good();
  }
  if (!ok) throw FeasibilityError(path + ": cannot write the octree");
  try {
    write_file_atomically(path, out.str());
  } catch (const Error& e) {
    throw FeasibilityError(std::string("cannot write the octree: ") + e.what());
  }
}

}  // namespace catf::feasibility
