#include "view_page.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <nlohmann/json.hpp>

#include "catf/dataset/feasibility_inputs.h"
#include "catf/feasibility/feasibility.h"
#include "viewer_page.h"

namespace catf::cli {
namespace {

using Json = nlohmann::ordered_json;
using FrameOf = std::function<Json(const std::string&)>;

double cm(double v) { return std::round(v * 100.0) / 100.0; }  // the page's precision: 1 cm

// Rings of the polygons that meet the region, their vertices closer than 0.1 m to the last kept
// one dropped: a city map stays a few megabytes around a scene.
Json polygons(const map::DrivableMap& m, const map::Box& region, std::size_t& vertices) {
  Json out = Json::array();
  const auto ring_json = [&](const map::Ring& r) {
    Json flat = Json::array();
    double lx = 1e300, ly = 1e300;
    for (const map::Point& p : r) {
      if (std::hypot(p.x - lx, p.y - ly) < 0.1) continue;
      flat.push_back(cm(p.x)), flat.push_back(cm(p.y));
      lx = p.x, ly = p.y, ++vertices;
    }
    return flat;
  };
  for (const map::Polygon& poly : m.polygons) {
    map::Box b;
    for (const map::Point& p : poly.outer) b.expand(p);
    if (b.max_x < region.min_x || b.min_x > region.max_x || b.max_y < region.min_y || b.min_y > region.max_y) continue;
    Json rings = Json::array({ring_json(poly.outer)});
    for (const map::Ring& h : poly.holes) rings.push_back(ring_json(h));
    out.push_back({{"box", {cm(b.min_x), cm(b.min_y), cm(b.max_x), cm(b.max_y)}}, {"rings", std::move(rings)}});
  }
  return out;
}

Json tracks_json(const dataset::Recording& rec) {
  Json out = Json::array();
  for (const dataset::Track& t : rec.tracks) {
    Json xy = Json::array(), h = Json::array(), v = Json::array(), present = Json::array();
    double length = 0.0, width = 0.0;
    for (std::size_t k = 0; k < t.states.size(); ++k) {
      const dataset::AgentState& s = t.states[k];
      xy.push_back(cm(s.x)), xy.push_back(cm(s.y));
      h.push_back(std::round(s.heading * 1000.0) / 1000.0);
      v.push_back(std::round(std::hypot(s.vx, s.vy) * 10.0) / 10.0);
      present.push_back(t.present[k] ? 1 : 0);
      if (t.present[k]) length = std::max(length, s.length), width = std::max(width, s.width);
    }
    out.push_back({{"id", t.id}, {"type", rec.type_names.at(t.type)}, {"first", t.first_frame}, {"n", t.states.size()},
                   {"l", cm(std::max(length, 0.5))}, {"w", cm(std::max(width, 0.5))}, {"xy", std::move(xy)},
                   {"h", std::move(h)}, {"v", std::move(v)}, {"p", std::move(present)}});
  }
  return out;
}

// The local frame of a scene id's @FRAME, or null when it has none.
Json frame_of(const std::string& scene, const dataset::Recording* rec) {
  const std::optional<dataset::SceneFrame> at = rec ? dataset::split_scene_frame(scene) : std::nullopt;
  return at ? Json(at->frame - rec->first_frame_id) : Json();
}

// Where the page is drawn: the agents and predictions with 50 m around, else the map's extent.
map::Box view_box(const ViewInputs& in, const feasibility::Predictions& pred) {
  map::Box region;
  if (in.recording)
    for (const dataset::Track& t : in.recording->tracks)
      for (std::size_t k = 0; k < t.states.size(); ++k)
        if (t.present[k]) region.expand({t.states[k].x, t.states[k].y});
  for (const map::Point& w : pred.waypoints) region.expand(w);
  if (region.empty()) return in.index->stats().map_extent;
  return {region.min_x - 50, region.min_y - 50, region.max_x + 50, region.max_y + 50};
}

// Each agent's hypotheses (confidence, waypoints, the steps off the road) and its r_o over all of them.
Json predictions_json(const ViewInputs& in, const feasibility::Predictions& pred, const FrameOf& frame_for) {
  const std::vector<std::uint8_t> flags = feasibility::check_waypoints(*in.index, pred);
  Json out = Json::array();
  for (std::size_t a = 0; a < pred.agents.size(); ++a) {
    const feasibility::AgentPrediction& ap = pred.agents[a];
    Json hyps = Json::array();
    std::size_t off = 0;
    for (std::size_t k = 0; k < ap.hypotheses(); ++k) {
      Json xy = Json::array(), offroad = Json::array();
      for (std::size_t t = 0; t < ap.steps; ++t) {
        const map::Point& w = pred.hypothesis(a, k)[t];
        xy.push_back(cm(w.x)), xy.push_back(cm(w.y));
        if (flags[ap.offset + k * ap.steps + t]) offroad.push_back(t), ++off;
      }
      hyps.push_back({{"c", ap.confidences[k]}, {"xy", std::move(xy)}, {"off", std::move(offroad)}});
    }
    const bool tracked = in.recording && in.recording->find_track(ap.agent_id) >= 0;
    const std::size_t waypoints = ap.steps * ap.hypotheses();
    out.push_back({{"track", tracked ? Json(ap.agent_id) : Json()}, {"frame", frame_for(ap.scene_id)},
                   {"ro", waypoints ? static_cast<double>(off) / static_cast<double>(waypoints) : 0.0},
                   {"hyps", std::move(hyps)}});
  }
  return out;
}

Json truth_json(const feasibility::GroundTruth& truth, const FrameOf& frame_for) {
  Json out = Json::array();
  for (const feasibility::AgentTruth& g : truth.agents) {
    Json xy = Json::array();
    for (std::size_t t = g.offset; t < g.offset + g.steps; ++t)
      if (truth.avail[t]) xy.push_back(cm(truth.waypoints[t].x)), xy.push_back(cm(truth.waypoints[t].y));
    out.push_back({{"frame", frame_for(g.scene_id)}, {"xy", std::move(xy)}});
  }
  return out;
}

// The page with `data` in place of its marker ("</" escaped: it would end the script early).
// Invalid UTF-8 (an agent type from a foreign file) is replaced, as catf's JSON writer does.
std::string fill_page(const Json& data) {
  std::string page = kViewerPage, text = data.dump(-1, ' ', false, Json::error_handler_t::replace);
  for (std::size_t at = text.find("</"); at != std::string::npos; at = text.find("</", at + 2)) text.replace(at, 2, "<\\/");
  const std::string marker = "/*CATF_DATA*/";
  return page.replace(page.find(marker), marker.size(), text);
}

}  // namespace

ViewPage view_page(const ViewInputs& in) {
  static const feasibility::Predictions no_predictions;
  static const feasibility::GroundTruth no_truth;
  const feasibility::Predictions& pred = in.predictions ? *in.predictions : no_predictions;
  const dataset::Recording* rec = in.recording;
  ViewPage page;
  const map::Box box = view_box(in, pred);
  // Predictions are drawn at their scene's @FRAME, else at in.frame, else at every frame; the
  // slider starts at in.frame, else at the first prediction's frame.
  const Json fixed = in.frame ? Json(*in.frame) : Json();
  const FrameOf frame_for = [&](const std::string& scene) {
    const Json f = frame_of(scene, rec);
    return f.is_null() ? fixed : f;
  };
  Json start = fixed;
  for (const feasibility::AgentPrediction& ap : pred.agents)
    if (start.is_null()) start = frame_for(ap.scene_id);
  Json data;
  data["extent"] = {cm(box.min_x), cm(box.min_y), cm(box.max_x), cm(box.max_y)};
  data["polygons"] = in.map ? polygons(*in.map, box, page.vertices) : Json::array();
  data["dt"] = rec ? rec->dt : 0.1;
  data["first_frame_id"] = rec ? rec->first_frame_id : 0;
  data["frames"] = rec ? rec->frame_count : 1;
  data["start_frame"] = start.is_null() ? Json(0) : start;
  data["tracks"] = rec ? tracks_json(*rec) : Json::array();
  data["predictions"] = predictions_json(in, pred, frame_for);
  data["truth"] = truth_json(in.truth ? *in.truth : no_truth, frame_for);
  page.polygons = data["polygons"].size(), page.tracks = data["tracks"].size(), page.agents = pred.agents.size();
  page.html = fill_page(data);
  return page;
}

}  // namespace catf::cli
