#include "support/tiled_map.h"

#include <string>

namespace catf::bench {

catf::map::DrivableMap tile_map(const catf::map::DrivableMap& map, int nx, int ny) {
  const catf::map::Box box = map.extent();
  catf::map::DrivableMap out;
  out.report.file = map.report.file + " tiled " + std::to_string(nx) + "x" + std::to_string(ny);
  out.polygons.reserve(map.polygons.size() * static_cast<std::size_t>(nx) * ny);
  auto shift = [](catf::map::Ring ring, double dx, double dy) {
    for (catf::map::Point& p : ring) p = {p.x + dx, p.y + dy};
    return ring;
  };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const double dx = i * box.width(), dy = j * box.height();
      for (const catf::map::Polygon& p : map.polygons) {
        catf::map::Polygon q = p;
        q.outer = shift(p.outer, dx, dy);
        for (catf::map::Ring& h : q.holes) h = shift(h, dx, dy);
        q.id += "@" + std::to_string(i) + "," + std::to_string(j);
        out.polygons.push_back(std::move(q));
      }
    }
  return out;
}

}  // namespace catf::bench
