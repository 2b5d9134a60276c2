#include "catf/dataset/raster.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <map>
#include <opencv2/imgproc.hpp>
#include <thread>
#include <tuple>

#include "catf/dataset/error.h"
#include "io_util.h"
#include "raster_impl.h"

namespace catf::dataset {
namespace {

cv::Scalar scalar(Rgb c) { return cv::Scalar(c.r, c.g, c.b); }

Rgb mix(Rgb a, Rgb b, double t) {  // t of a, 1 - t of b
  const auto m = [t](std::uint8_t x, std::uint8_t y) { return static_cast<std::uint8_t>(std::lround(t * x + (1.0 - t) * y)); };
  return Rgb{m(a.r, b.r), m(a.g, b.g), m(a.b, b.b)};
}

std::vector<LaneEdge> collect_edges(const map::DrivableMap& map) {
  // Key: the edge's endpoints in a canonical order, as exact doubles.
  using Key = std::tuple<double, double, double, double>;
  std::map<Key, int> count;
  std::vector<LaneEdge> edges;
  const auto add_ring = [&](const map::Ring& ring) {
    for (std::size_t i = 0; i < ring.size(); ++i) {
      const map::Point& a = ring[i];
      const map::Point& b = ring[(i + 1) % ring.size()];
      Key k = std::make_tuple(a.x, a.y, b.x, b.y);
      if (std::tie(b.x, b.y) < std::tie(a.x, a.y)) k = std::make_tuple(b.x, b.y, a.x, a.y);
      ++count[k];
      edges.push_back(LaneEdge{a.x, a.y, b.x, b.y, false});
    }
  };
  for (const map::Polygon& p : map.polygons) {
    add_ring(p.outer);
    for (const map::Ring& h : p.holes) add_ring(h);
  }
  for (LaneEdge& e : edges) {
    Key k = std::make_tuple(e.ax, e.ay, e.bx, e.by);
    if (std::tie(e.bx, e.by) < std::tie(e.ax, e.ay)) k = std::make_tuple(e.bx, e.by, e.ax, e.ay);
    e.shared = count[k] > 1;
  }
  // Dividers first, so borders are drawn over them.
  std::stable_partition(edges.begin(), edges.end(), [](const LaneEdge& e) { return e.shared; });
  return edges;
}

// Draws the lane edges through `to_px` (map -> pixel) into img.
template <class ToPx>
void draw_edges(cv::Mat& img, const std::vector<LaneEdge>& edges, const RasterColors& colors, ToPx to_px, double min_x,
                double min_y, double max_x, double max_y) {
  constexpr int kShift = 4;
  constexpr double kScale = 1 << kShift;
  for (const LaneEdge& e : edges) {
    if (std::max(e.ax, e.bx) < min_x || std::min(e.ax, e.bx) > max_x || std::max(e.ay, e.by) < min_y || std::min(e.ay, e.by) > max_y)
      continue;
    const cv::Point2d a = to_px(e.ax, e.ay), b = to_px(e.bx, e.by);
    cv::line(img, cv::Point(static_cast<int>(std::lround(a.x * kScale)), static_cast<int>(std::lround(a.y * kScale))),
             cv::Point(static_cast<int>(std::lround(b.x * kScale)), static_cast<int>(std::lround(b.y * kScale))),
             scalar(e.shared ? colors.lane_divider : colors.road_border), 1, cv::LINE_AA, kShift);
  }
}

}  // namespace

MapLayer::MapLayer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
MapLayer::~MapLayer() = default;
double MapLayer::resolution() const { return impl_->resolution; }
int MapLayer::width() const { return impl_->image.cols; }
int MapLayer::height() const { return impl_->image.rows; }
bool MapLayer::coarsened() const { return impl_->coarsened; }
double MapLayer::build_ms() const { return impl_->build_ms; }
const MapLayerOptions& MapLayer::options() const { return impl_->options; }

std::shared_ptr<const MapLayer> MapLayer::build(const map::DrivableMap* map, const map::GridIndex& index,
                                                const MapLayerOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  if (!(options.resolution > 0.0) || !std::isfinite(options.resolution)) throw DataError("map layer: resolution must be positive");
  auto impl = std::make_unique<Impl>();
  impl->options = options;
  // The map's extent as the index records it (the box of its polygons), as the off-road checks
  // use it: beyond it, the unmapped colour.
  const map::Box mapped = index.stats().map_extent;
  if (mapped.empty()) throw DataError("map layer: the map has an empty extent");
  map::Box box = mapped;
  const double margin = std::max(0.0, options.margin);
  box.min_x -= margin, box.min_y -= margin, box.max_x += margin, box.max_y += margin;
  double res = options.resolution;
  const double pixels = (box.width() / res + 1.0) * (box.height() / res + 1.0);
  if (pixels > static_cast<double>(options.max_pixels)) {
    res *= std::sqrt(pixels / static_cast<double>(options.max_pixels)) * 1.001;
    impl->coarsened = true;
  }
  const int w = static_cast<int>(std::ceil(box.width() / res)) + 1, h = static_cast<int>(std::ceil(box.height() / res)) + 1;
  impl->resolution = res;
  impl->x0 = box.min_x;
  impl->y1 = box.max_y;
  impl->image.create(h, w, CV_8UC3);

  // Drivable area: the index's exact answer at every pixel centre, rows split over threads.
  unsigned threads = options.threads ? options.threads : std::max(1u, std::thread::hardware_concurrency());
  threads = std::min<unsigned>(threads, static_cast<unsigned>(h));
  const Rgb on = options.colors.drivable, off = options.colors.background, unmapped = options.colors.unmapped;
  const auto rows = [&](int r0, int r1) {
    std::vector<double> xs(static_cast<std::size_t>(w)), ys(static_cast<std::size_t>(w));
    std::vector<std::uint8_t> out(static_cast<std::size_t>(w));
    for (int j = 0; j < w; ++j) xs[static_cast<std::size_t>(j)] = impl->x0 + j * res;
    for (int i = r0; i < r1; ++i) {
      std::fill(ys.begin(), ys.end(), impl->y1 - i * res);
      index.drivable(xs.data(), ys.data(), xs.size(), out.data());
      std::uint8_t* px = impl->image.ptr<std::uint8_t>(i);
      for (int j = 0; j < w; ++j, px += 3) {
        const std::size_t k = static_cast<std::size_t>(j);
        const Rgb c = out[k] ? on : (mapped.contains(xs[k], ys[k]) ? off : unmapped);
        px[0] = c.r, px[1] = c.g, px[2] = c.b;
      }
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < threads; ++t)
    pool.emplace_back(rows, static_cast<int>(static_cast<long>(h) * t / threads), static_cast<int>(static_cast<long>(h) * (t + 1) / threads));
  for (std::thread& t : pool) t.join();

  if (map) impl->edges = collect_edges(*map);
  if (map && options.draw_lanes) {
    const double x0 = impl->x0, y1 = impl->y1;
    draw_edges(impl->image, impl->edges, options.colors,
               [&](double x, double y) { return cv::Point2d((x - x0) / res, (y1 - y) / res); }, -INFINITY, -INFINITY, INFINITY,
               INFINITY);
  }
  impl->mapped = mapped;
  impl->build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return std::make_shared<const MapLayer>(std::move(impl));
}

Rasterizer::Rasterizer(std::shared_ptr<const MapLayer> layer, RasterOptions options) : layer_(std::move(layer)), options_(options) {
  if (!layer_) throw DataError("rasterizer: no map layer");
  if (options_.width < 1 || options_.height < 1 || options_.width > 16384 || options_.height > 16384)
    throw DataError("rasterizer: width and height must be 1..16384");
  if (!(options_.resolution > 0.0) || !std::isfinite(options_.resolution)) throw DataError("rasterizer: resolution must be positive");
  if (!std::isfinite(options_.agent_x) || !std::isfinite(options_.agent_y)) throw DataError("rasterizer: agent position must be finite");
  if (options_.history < 0) throw DataError("rasterizer: history must be >= 0");
}

Eigen::Affine2d Rasterizer::world_to_pixel(const AgentState& t) const {
  // u = u0 + forward / r, v = v0 - left / r, with (forward, left) the agent-frame coordinates.
  const double c = std::cos(t.heading), s = std::sin(t.heading), r = options_.resolution;
  const double u0 = options_.agent_x * options_.width, v0 = options_.agent_y * options_.height;
  Eigen::Matrix3d m;
  m << c / r, s / r, u0 - (c * t.x + s * t.y) / r,  //
      s / r, -c / r, v0 - (s * t.x - c * t.y) / r,   //
      0, 0, 1;
  Eigen::Affine2d a;
  a.matrix() = m;
  return a;
}

namespace {

struct View {
  Eigen::Affine2d to_px;
  double cx, cy, radius;  // a circle around the image, map frame
};

View make_view(const Rasterizer& r, const AgentState& target) {
  const RasterOptions& o = r.options();
  View v;
  v.to_px = r.world_to_pixel(target);
  const Eigen::Vector2d centre = v.to_px.inverse() * Eigen::Vector2d(0.5 * o.width, 0.5 * o.height);
  v.cx = centre.x();
  v.cy = centre.y();
  v.radius = 0.5 * std::hypot(o.width, o.height) * o.resolution + 12.0;
  return v;
}

void draw_box(cv::Mat& img, const View& view, const AgentState& s, Rgb color) {
  constexpr int kShift = 4;
  constexpr double kScale = 1 << kShift;
  const double c = std::cos(s.heading), sn = std::sin(s.heading);
  const double hl = 0.5 * std::max(s.length, 0.3), hw = 0.5 * std::max(s.width, 0.3);
  const double corners[4][2] = {{hl, hw}, {hl, -hw}, {-hl, -hw}, {-hl, hw}};
  cv::Point pts[4];
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector2d w(s.x + c * corners[k][0] - sn * corners[k][1], s.y + sn * corners[k][0] + c * corners[k][1]);
    const Eigen::Vector2d p = view.to_px * w;
    pts[k] = cv::Point(static_cast<int>(std::lround(p.x() * kScale)), static_cast<int>(std::lround(p.y() * kScale)));
  }
  cv::fillConvexPoly(img, pts, 4, scalar(color), cv::LINE_8, kShift);
}

// The agents: afterimages oldest first (fainter), then the current boxes, the target last.
void draw_agents(cv::Mat& img, const RasterOptions& o, const View& view, const Recording& rec, std::size_t track,
                 std::int64_t frame) {
  const int h = o.history;
  for (int k = 0; k <= h; ++k) {
    const std::int64_t f = frame - h + k;
    if (f < 0 || f >= rec.frame_count) continue;
    const double fade = static_cast<double>(k + 1) / static_cast<double>(h + 1);
    const Rgb other = mix(o.colors.others, o.colors.drivable, fade), target = mix(o.colors.target, o.colors.drivable, fade);
    if (o.draw_others)
      for (const Recording::Presence* p = rec.frame_begin(f); p != rec.frame_end(f); ++p) {
        if (p->track == track) continue;
        const AgentState& s = rec.tracks[p->track].states[p->offset];
        if (std::fabs(s.x - view.cx) > view.radius || std::fabs(s.y - view.cy) > view.radius) continue;
        draw_box(img, view, s, other);
      }
    if (const AgentState* s = rec.tracks[track].at(f)) draw_box(img, view, *s, target);
  }
}

const AgentState& target_state(const Recording& rec, std::size_t track, std::int64_t frame) {
  if (track >= rec.tracks.size()) throw DataError(rec.scene_id + ": track index " + std::to_string(track) + " out of range");
  const AgentState* s = rec.tracks[track].at(frame);
  if (!s)
    throw DataError(rec.scene_id + ": agent " + rec.tracks[track].id + " is not present at frame " +
                    std::to_string(rec.first_frame_id + frame));
  return *s;
}

}  // namespace

void Rasterizer::render(const Recording& rec, std::size_t track, std::int64_t frame, std::uint8_t* rgb) const {
  const AgentState& target = target_state(rec, track, frame);
  const MapLayer::Impl& L = layer_->impl();
  cv::Mat out(options_.height, options_.width, CV_8UC3, rgb);
  // Output pixel (u, v) -> map (x, y) -> layer pixel ((x - x0) / lr, (y1 - y) / lr).
  const View view = make_view(*this, target);
  const Eigen::Affine2d px_to_world = view.to_px.inverse();
  const Eigen::Matrix3d m = px_to_world.matrix();
  const double lr = L.resolution;
  cv::Matx23d warp((m(0, 0)) / lr, m(0, 1) / lr, (m(0, 2) - L.x0) / lr,  //
                   -m(1, 0) / lr, -m(1, 1) / lr, (L.y1 - m(1, 2)) / lr);
  // Beyond the layer (the map's extent plus a margin) the map says nothing.
  cv::warpAffine(L.image, out, warp, out.size(), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_CONSTANT,
                 scalar(L.options.colors.unmapped));
  draw_agents(out, options_, view, rec, track, frame);
}

Image Rasterizer::render(const Recording& rec, std::size_t track, std::int64_t frame) const {
  Image img;
  img.width = options_.width;
  img.height = options_.height;
  img.rgb.resize(static_cast<std::size_t>(img.width) * img.height * 3);
  render(rec, track, frame, img.rgb.data());
  return img;
}

void Rasterizer::render_uncached(const map::GridIndex& index, const Recording& rec, std::size_t track, std::int64_t frame,
                                 std::uint8_t* rgb) const {
  const AgentState& target = target_state(rec, track, frame);
  cv::Mat out(options_.height, options_.width, CV_8UC3, rgb);
  const View view = make_view(*this, target);
  const Eigen::Affine2d px_to_world = view.to_px.inverse();
  const std::size_t w = static_cast<std::size_t>(options_.width);
  std::vector<double> xs(w), ys(w);
  std::vector<std::uint8_t> d(w);
  const Rgb on = options_.colors.drivable, off = options_.colors.background, unmapped = layer_->options().colors.unmapped;
  const map::Box& mapped = layer_->impl().mapped;
  for (int v = 0; v < options_.height; ++v) {
    for (std::size_t u = 0; u < w; ++u) {
      const Eigen::Vector2d p = px_to_world * Eigen::Vector2d(static_cast<double>(u), v);
      xs[u] = p.x();
      ys[u] = p.y();
    }
    index.drivable(xs.data(), ys.data(), w, d.data());
    std::uint8_t* px = out.ptr<std::uint8_t>(v);
    for (std::size_t u = 0; u < w; ++u, px += 3) {
      const Rgb c = d[u] ? on : (mapped.contains(xs[u], ys[u]) ? off : unmapped);
      px[0] = c.r, px[1] = c.g, px[2] = c.b;
    }
  }
  if (layer_->options().draw_lanes)
    draw_edges(out, layer_->impl().edges, options_.colors,
               [&](double x, double y) {
                 const Eigen::Vector2d p = view.to_px * Eigen::Vector2d(x, y);
                 return cv::Point2d(p.x(), p.y());
               },
               view.cx - view.radius, view.cy - view.radius, view.cx + view.radius, view.cy + view.radius);
  draw_agents(out, options_, view, rec, track, frame);
}

void draw_text(Image& image, int u, int v, const std::string& text, Rgb color, double scale) {
  cv::Mat out(image.height, image.width, CV_8UC3, image.rgb.data());
  cv::putText(out, text, cv::Point(u + 1, v + 1), cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(out, text, cv::Point(u, v), cv::FONT_HERSHEY_SIMPLEX, scale, scalar(color), 1, cv::LINE_AA);
}

namespace {

const Rgb kPalette[] = {{255, 50, 50}, {255, 160, 0}, {240, 240, 0}, {230, 60, 230}, {0, 230, 230}, {255, 120, 160}};
Rgb rank_colour(std::size_t rank) { return kPalette[rank % (sizeof(kPalette) / sizeof(kPalette[0]))]; }

double text_scale(const Image& image) { return std::clamp(image.width / 900.0, 0.3, 0.8); }

cv::Rect text_box(const std::string& text, cv::Point at, double scale) {
  int base = 0;
  const cv::Size size = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &base);
  return {at.x - 1, at.y - size.height - 1, size.width + 3, size.height + base + 3};
}

// A label near `anchor` where it overlaps none of `taken` (tried around the anchor, farther and
// farther); false when no free place is near.
bool free_place(const std::string& text, cv::Point anchor, double scale, const std::vector<cv::Rect>& taken,
                const cv::Rect& bounds, cv::Point& at) {
  static const int dx[] = {6, 6, -1, -1, 6, -1, 12, -12};
  static const int dy[] = {12, -4, 12, -4, 24, 24, 0, 0};
  for (int ring = 1; ring <= 3; ++ring)
    for (int k = 0; k < 8; ++k) {
      const cv::Point p(anchor.x + ring * dx[k] - (dx[k] < 0 ? text_box(text, {0, 0}, scale).width : 0), anchor.y + ring * dy[k]);
      const cv::Rect box = text_box(text, p, scale);
      if ((box & bounds) != box) continue;
      if (std::none_of(taken.begin(), taken.end(), [&](const cv::Rect& r) { return (r & box).area() > 0; })) {
        at = p;
        return true;
      }
    }
  return false;
}

}  // namespace

void draw_hypotheses(Image& image, const Eigen::Affine2d& to_px, const std::vector<Hypothesis>& hypotheses,
                     const std::vector<Eigen::Vector2d>& truth) {
  cv::Mat out(image.height, image.width, CV_8UC3, image.rgb.data());
  constexpr int kShift = 4;
  constexpr double kScale = 1 << kShift;
  const auto px = [&](const Eigen::Vector2d& w) {
    const Eigen::Vector2d p = to_px * w;
    return cv::Point(static_cast<int>(std::lround(p.x() * kScale)), static_cast<int>(std::lround(p.y() * kScale)));
  };
  const int thickness = std::max(1, image.width / 300);
  for (const Eigen::Vector2d& t : truth)
    cv::circle(out, px(t), static_cast<int>((0.8 + 0.6 * thickness) * kScale), cv::Scalar(255, 255, 255), -1, cv::LINE_AA, kShift);
  // Least confident first, so the most confident is drawn on top; colours by rank.
  std::vector<std::size_t> order(hypotheses.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return hypotheses[a].confidence > hypotheses[b].confidence; });
  for (std::size_t rank = order.size(); rank-- > 0;) {
    const Hypothesis& h = hypotheses[order[rank]];
    if (h.xy.empty()) continue;
    std::vector<cv::Point> pts;
    for (const Eigen::Vector2d& p : h.xy) pts.push_back(px(p));
    cv::polylines(out, pts, false, scalar(rank_colour(rank)), thickness, cv::LINE_AA, kShift);
    cv::circle(out, pts.back(), static_cast<int>((1.5 + thickness) * kScale), scalar(rank_colour(rank)), -1, cv::LINE_AA, kShift);
  }
  // The legend, top right: what the marks are, and each hypothesis' confidence by rank.
  const double scale = text_scale(image);
  const int line = static_cast<int>(std::lround(22 * scale / 0.45));
  std::vector<std::string> rows = {"o truth", "history (fading)"};
  for (std::size_t rank = 0; rank < order.size(); ++rank) {
    char buf[48];
    std::snprintf(buf, sizeof buf, "%zu: p = %.2f", rank + 1, hypotheses[order[rank]].confidence);
    rows.push_back(buf);
  }
  int width = 0;
  for (const std::string& r : rows) width = std::max(width, text_box(r, {0, 0}, scale).width);
  const cv::Rect legend(image.width - width - 16, 4, width + 12, line * static_cast<int>(rows.size()) + 8);
  cv::Mat roi = out(legend & cv::Rect(0, 0, image.width, image.height));
  roi = roi * 0.35;  // darkened behind the text
  std::vector<cv::Rect> taken = {legend};
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const Rgb colour = r == 0 ? Rgb{255, 255, 255} : r == 1 ? Rgb{0, 230, 0} : rank_colour(r - 2);
    draw_text(image, legend.x + 6, legend.y + 4 + line * static_cast<int>(r + 1) - line / 4, rows[r], colour, scale);
  }
  // Each hypothesis' rank beside its end, where it overlaps no other label.
  const cv::Rect bounds(0, 0, image.width, image.height);
  for (std::size_t rank = 0; rank < order.size(); ++rank) {
    const Hypothesis& h = hypotheses[order[rank]];
    if (h.xy.empty()) continue;
    const Eigen::Vector2d end = to_px * h.xy.back();
    const std::string label = std::to_string(rank + 1);
    cv::Point at;
    if (!free_place(label, cv::Point(static_cast<int>(end.x()), static_cast<int>(end.y())), scale, taken, bounds, at)) continue;
    taken.push_back(text_box(label, at, scale));
    draw_text(image, at.x, at.y, label, rank_colour(rank), scale);
  }
  draw_scale_bar(image, to_px.linear().col(0).norm());
}

void draw_scale_bar(Image& image, double pixels_per_metre) {
  if (!(pixels_per_metre > 0.0)) return;
  // The longest round length (1, 2, 5 x 10^k m) within a fifth of the picture's width.
  const double most = image.width / 5.0 / pixels_per_metre;
  double metres = std::pow(10.0, std::floor(std::log10(most)));
  for (double m : {5.0, 2.0})
    if (metres * m <= most) {
      metres *= m;
      break;
    }
  cv::Mat out(image.height, image.width, CV_8UC3, image.rgb.data());
  const int length = static_cast<int>(std::lround(metres * pixels_per_metre));
  const int x = 10, y = image.height - 12, tick = std::max(3, image.height / 120);
  const cv::Scalar white(255, 255, 255);
  cv::line(out, {x, y}, {x + length, y}, white, std::max(1, image.width / 400), cv::LINE_AA);
  cv::line(out, {x, y - tick}, {x, y + tick}, white, 1, cv::LINE_AA);
  cv::line(out, {x + length, y - tick}, {x + length, y + tick}, white, 1, cv::LINE_AA);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g m", metres);
  draw_text(image, x + length + 6, y + tick, buf, Rgb{255, 255, 255}, text_scale(image));
}

}  // namespace catf::dataset
