// CommonRoad XML dynamic obstacles: <dynamicObstacle> (2020a) and <obstacle> with role dynamic
// (2018b), the initial state plus the trajectory's states, one frame per time step. Uncertain
// values are read where they appear: a position given as shapes (rectangle, circle, polygon) at
// their centre, an interval at its midpoint; Recording::approximate_states counts such states.
#include <pugixml.hpp>

#include <algorithm>
#include <cmath>
#include <map>

#include "catf/dataset/readers.h"
#include "io_util.h"

namespace catf::dataset {
namespace {

struct Ctx {
  const std::string& text;
  const std::string& name;
  [[noreturn]] void fail(pugi::xml_node node, const std::string& what) const {
    const std::size_t line = node ? detail::line_of(text, static_cast<std::size_t>(std::max<std::ptrdiff_t>(node.offset_debug(), 0))) : 0;
    throw DataError(name + ":" + std::to_string(line) + ": " + what);
  }
  double number(pugi::xml_node node, const std::string& where) const {
    double v = 0.0;
    const std::string_view text_value = detail::trim(node.child_value());
    if (!detail::parse_finite(text_value, v))
      fail(node, where + " <" + node.name() + ">: '" + std::string(text_value) + "' is not a finite number");
    return v;
  }
  // A CommonRoad value: <exact>, or the midpoint of <intervalStart>/<intervalEnd> (then
  // *uncertain is set, when given).
  bool value(pugi::xml_node parent, const char* child, const std::string& where, double& out,
             bool* uncertain = nullptr) const {
    const pugi::xml_node node = parent.child(child);
    if (uncertain) *uncertain = false;
    if (!node) return false;
    if (const pugi::xml_node e = node.child("exact")) {
      out = number(e, where + " " + child);
      return true;
    }
    const pugi::xml_node a = node.child("intervalStart"), b = node.child("intervalEnd");
    if (a && b) {
      const double lo = number(a, where + " " + child), hi = number(b, where + " " + child);
      if (hi < lo) fail(node, where + ": <" + child + "> interval ends before it starts");
      out = 0.5 * (lo + hi);
      if (uncertain) *uncertain = true;
      return true;
    }
    fail(node, where + ": <" + child + "> has neither <exact> nor an interval");
  }
};

struct ObstacleState {
  std::int64_t time;
  AgentState state;
  bool has_velocity;
  bool approximate;  // some value was uncertain (a shape, an interval): its centre was taken
};

// A shape's centre: <rectangle>/<circle> give a <center>, a <polygon> its vertices' mean.
bool shape_centre(const Ctx& ctx, pugi::xml_node shape, const std::string& where, double& x, double& y) {
  const std::string tag = shape.name();
  if (tag == "rectangle" || tag == "circle") {
    const pugi::xml_node c = shape.child("center");
    if (!c || !c.child("x") || !c.child("y")) ctx.fail(shape, where + ": <" + tag + "> needs a <center> with <x> and <y>");
    x = ctx.number(c.child("x"), where);
    y = ctx.number(c.child("y"), where);
    return true;
  }
  if (tag == "polygon") {
    double sx = 0.0, sy = 0.0;
    std::size_t n = 0;
    for (pugi::xml_node pt : shape.children("point")) {
      if (!pt.child("x") || !pt.child("y")) ctx.fail(pt, where + ": <point> needs <x> and <y>");
      sx += ctx.number(pt.child("x"), where);
      sy += ctx.number(pt.child("y"), where);
      ++n;
    }
    if (n == 0) ctx.fail(shape, where + ": <polygon> has no points");
    x = sx / static_cast<double>(n);
    y = sy / static_cast<double>(n);
    return true;
  }
  return false;
}

// The position: an exact <point>, or the centre of the shapes given (their mean when several).
void read_position(const Ctx& ctx, pugi::xml_node position, const std::string& where, ObstacleState& out) {
  if (const pugi::xml_node point = position.child("point")) {
    if (!point.child("x") || !point.child("y")) ctx.fail(point, where + ": <point> needs <x> and <y>");
    out.state.x = ctx.number(point.child("x"), where);
    out.state.y = ctx.number(point.child("y"), where);
    return;
  }
  double sx = 0.0, sy = 0.0;
  std::size_t n = 0;
  for (pugi::xml_node shape : position.children()) {
    double x = 0.0, y = 0.0;
    if (shape.type() != pugi::node_element || !shape_centre(ctx, shape, where, x, y)) continue;
    sx += x;
    sy += y;
    ++n;
  }
  if (n == 0)
    ctx.fail(position, where + ": <position> has no <point>, <rectangle>, <circle> or <polygon> (a position "
                               "given only as a lanelet cannot be placed)");
  out.state.x = sx / static_cast<double>(n);
  out.state.y = sy / static_cast<double>(n);
  out.approximate = true;
}

ObstacleState read_state(const Ctx& ctx, pugi::xml_node node, const std::string& where) {
  ObstacleState out{};
  const pugi::xml_node position = node.child("position");
  if (!position) ctx.fail(node, where + " has no <position>");
  read_position(ctx, position, where, out);
  double t = 0.0;
  bool uncertain = false;
  if (!ctx.value(node, "time", where, t, &uncertain)) ctx.fail(node, where + " has no <time>");
  if (uncertain) t = std::floor(t);  // an interval of steps: its midpoint, rounded down to a step
  if (t != std::floor(t) || std::fabs(t) > 1e12) ctx.fail(node.child("time"), where + ": time step " + std::to_string(t) + " is not an integer");
  out.time = static_cast<std::int64_t>(t);
  out.approximate = out.approximate || uncertain;
  double heading = 0.0;
  if (!ctx.value(node, "orientation", where, heading, &uncertain)) ctx.fail(node, where + " has no <orientation>");
  out.approximate = out.approximate || uncertain;
  out.state.heading = heading;
  double v = 0.0, v_lat = 0.0;
  out.has_velocity = ctx.value(node, "velocity", where, v, &uncertain);
  out.approximate = out.approximate || (out.has_velocity && uncertain);
  if (ctx.value(node, "velocityY", where, v_lat, &uncertain))  // 2020a: lateral speed, when given
    out.approximate = out.approximate || uncertain;
  out.state.vx = v * std::cos(heading) - v_lat * std::sin(heading);
  out.state.vy = v * std::sin(heading) + v_lat * std::cos(heading);
  return out;
}

struct Obstacle {
  std::string id, type;
  double length, width;
  std::vector<ObstacleState> states;
  pugi::xml_node node;
};

pugi::xml_node commonroad_root(const pugi::xml_document& doc, const pugi::xml_parse_result& parsed, const std::string& text,
                               const std::string& name) {
  if (!parsed)
    throw DataError(name + ":" + std::to_string(detail::line_of(text, static_cast<std::size_t>(std::max<std::ptrdiff_t>(parsed.offset, 0)))) +
                    ": malformed XML (" + parsed.description() + ")");
  const pugi::xml_node root = doc.child("commonRoad");
  if (!root) throw DataError(name + ": no <commonRoad> root element");
  return root;
}

// The recording's name (the benchmark id, else the file's stem) and its time step.
Recording empty_recording(const Ctx& ctx, pugi::xml_node root) {
  Recording rec;
  rec.source = ctx.name;
  rec.format = "commonroad";
  rec.scene_id = root.attribute("benchmarkID") ? root.attribute("benchmarkID").value() : catf::file_stem(ctx.name);
  if (rec.scene_id.empty()) rec.scene_id = catf::file_stem(ctx.name);
  rec.dt = 0.1;
  if (const pugi::xml_attribute a = root.attribute("timeStepSize")) {
    double dt = 0.0;
    if (!detail::parse_finite(detail::trim(a.value()), dt) || dt <= 0.0) ctx.fail(root, std::string("timeStepSize '") + a.value() + "' is not a positive number");
    rec.dt = dt;
  }
  return rec;
}

// <dynamicObstacle> (2020a), or <obstacle> with role dynamic (2018b).
bool is_dynamic_obstacle(pugi::xml_node node) {
  const std::string tag = node.name();
  if (tag != "dynamicObstacle" && tag != "obstacle") return false;
  return tag != "obstacle" || std::string(detail::trim(node.child_value("role"))) == "dynamic";
}

// The extent from the <shape>: a rectangle's, a circle's diameter, a polygon's bounding box.
void read_extent(const Ctx& ctx, pugi::xml_node shape, const std::string& where, Obstacle& ob) {
  if (const pugi::xml_node r = shape.child("rectangle")) {
    if (!r.child("length") || !r.child("width")) ctx.fail(r, where + ": <rectangle> needs <length> and <width>");
    ob.length = ctx.number(r.child("length"), where + " shape");
    ob.width = ctx.number(r.child("width"), where + " shape");
  } else if (const pugi::xml_node c = shape.child("circle")) {
    if (!c.child("radius")) ctx.fail(c, where + ": <circle> needs <radius>");
    ob.length = ob.width = 2.0 * ctx.number(c.child("radius"), where + " shape");
  } else if (const pugi::xml_node p = shape.child("polygon")) {
    double lo_x = INFINITY, hi_x = -INFINITY, lo_y = INFINITY, hi_y = -INFINITY;
    for (pugi::xml_node pt : p.children("point")) {
      const double x = ctx.number(pt.child("x"), where + " shape"), y = ctx.number(pt.child("y"), where + " shape");
      lo_x = std::min(lo_x, x), hi_x = std::max(hi_x, x), lo_y = std::min(lo_y, y), hi_y = std::max(hi_y, y);
    }
    if (!(hi_x >= lo_x)) ctx.fail(p, where + ": <polygon> has no points");
    ob.length = hi_x - lo_x;
    ob.width = hi_y - lo_y;
  } else {
    ctx.fail(shape, where + ": <shape> has no rectangle, circle or polygon");
  }
  if (ob.length < 0 || ob.width < 0) ctx.fail(shape, where + ": negative extent");
}

// The initial state and the trajectory's states, sorted by time step, each step once.
std::vector<ObstacleState> read_states(const Ctx& ctx, pugi::xml_node node, const std::string& where) {
  std::vector<ObstacleState> states;
  if (const pugi::xml_node init = node.child("initialState")) states.push_back(read_state(ctx, init, where + " initial state"));
  std::size_t k = 0;
  for (pugi::xml_node st : node.child("trajectory").children("state"))
    states.push_back(read_state(ctx, st, where + " trajectory state " + std::to_string(k++)));
  if (states.empty()) ctx.fail(node, where + " has neither an initial state nor a trajectory");
  std::stable_sort(states.begin(), states.end(), [](const ObstacleState& a, const ObstacleState& b) { return a.time < b.time; });
  for (std::size_t i = 1; i < states.size(); ++i)
    if (states[i].time == states[i - 1].time)
      ctx.fail(node, where + " has time step " + std::to_string(states[i].time) + " twice");
  return states;
}

Obstacle read_obstacle(const Ctx& ctx, pugi::xml_node node) {
  const std::string tag = node.name();
  Obstacle ob;
  ob.node = node;
  ob.id = node.attribute("id").value();
  if (ob.id.empty()) ctx.fail(node, "<" + tag + "> without an id");
  const std::string where = tag + " " + ob.id;
  ob.type = std::string(detail::trim(node.child_value("type")));
  if (ob.type.empty()) ob.type = "unknown";
  const pugi::xml_node shape = node.child("shape");
  if (!shape) ctx.fail(node, where + " has no <shape>");
  read_extent(ctx, shape, where, ob);
  ob.states = read_states(ctx, node, where);
  return ob;
}

// The frames span every obstacle's time steps; each obstacle becomes a track.
void add_tracks(std::vector<Obstacle>& obstacles, Recording& rec) {
  SpanBudget spans(rec.source);
  for (const Obstacle& ob : obstacles) spans.track(ob.id, ob.states.front().time, ob.states.back().time, ob.states.size());
  const auto [lo, hi] = spans.tracks_frames();
  if (hi - lo >= (std::int64_t{1} << 31)) throw DataError(rec.source + ": time steps span more than 2^31 steps");
  rec.first_frame_id = lo;
  rec.frame_count = hi - lo + 1;
  for (Obstacle& ob : obstacles) {
    const std::uint16_t type = rec.intern_type(ob.type);
    std::vector<Observation> obs;
    for (ObstacleState& s : ob.states) {
      rec.approximate_states += s.approximate ? 1 : 0;
      s.state.length = ob.length;
      s.state.width = ob.width;
      s.state.type = type;
      obs.push_back({s.time - lo, s.state, s.has_velocity, true});
    }
    rec.tracks.push_back(assemble_track(ob.id, obs, rec.dt));
  }
}

}  // namespace

Recording parse_commonroad(const std::string& text, const std::string& name) {
  pugi::xml_document doc;
  const pugi::xml_parse_result parsed = doc.load_buffer(text.data(), text.size());
  const pugi::xml_node root = commonroad_root(doc, parsed, text, name);
  const Ctx ctx{text, name};
  Recording rec = empty_recording(ctx, root);
  std::vector<Obstacle> obstacles;
  for (pugi::xml_node node : root.children())
    if (is_dynamic_obstacle(node)) obstacles.push_back(read_obstacle(ctx, node));
  if (obstacles.empty()) throw DataError(name + ": no dynamic obstacles (<dynamicObstacle> or <obstacle> with role dynamic)");
  add_tracks(obstacles, rec);
  finish_track_types(rec);
  rec.index_frames();
  return rec;
}

Recording read_commonroad(const std::string& path) { return parse_commonroad(read_file_as<DataError>(path, text_input("CommonRoad file", false)), path); }

}  // namespace catf::dataset
