// l5kit zarr v2: scenes (frame_index_interval), frames (agent_index_interval, ego pose),
// agents (centroid, extent, yaw, velocity, track_id, label_probabilities).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <unordered_map>

#include "catf/dataset/readers.h"
#include "io_util.h"
#include "zarr.h"

namespace catf::dataset {
namespace {

// l5kit.data.labels.PERCEPTION_LABELS, used when the root .zattrs does not list them.
const std::vector<std::string> kL5kitLabels = {
    "PERCEPTION_LABEL_NOT_SET", "PERCEPTION_LABEL_UNKNOWN", "PERCEPTION_LABEL_DONTCARE", "PERCEPTION_LABEL_CAR",
    "PERCEPTION_LABEL_VAN", "PERCEPTION_LABEL_TRAM", "PERCEPTION_LABEL_BUS", "PERCEPTION_LABEL_TRUCK",
    "PERCEPTION_LABEL_EMERGENCY_VEHICLE", "PERCEPTION_LABEL_OTHER_VEHICLE", "PERCEPTION_LABEL_BICYCLE",
    "PERCEPTION_LABEL_MOTORCYCLE", "PERCEPTION_LABEL_CYCLIST", "PERCEPTION_LABEL_MOTORCYCLIST",
    "PERCEPTION_LABEL_PEDESTRIAN", "PERCEPTION_LABEL_ANIMAL", "AVRESEARCH_LABEL_DONTCARE"};

std::string short_label(std::string s) {
  const std::string prefix = "PERCEPTION_LABEL_";
  if (s.rfind(prefix, 0) == 0) s = s.substr(prefix.size());
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::vector<std::string> read_labels(const std::filesystem::path& root, std::size_t count) {
  std::vector<std::string> labels = kL5kitLabels;
  const std::filesystem::path attrs = root / ".zattrs";
  std::error_code ec;
  if (std::filesystem::exists(attrs, ec)) {
    try {
      const nlohmann::json j = nlohmann::json::parse(read_file_as<DataError>(attrs.string(), text_input("zarr attributes", false, std::size_t{64} << 20)));
      if (j.is_object() && j.contains("labels") && j["labels"].is_array()) {
        std::vector<std::string> from_file;
        for (const auto& l : j["labels"])
          if (l.is_string()) from_file.push_back(l.get<std::string>());
        if (from_file.size() == count) labels = from_file;
      }
    } catch (const nlohmann::json::exception& e) {
      throw DataError(attrs.string() + ": malformed JSON (" + e.what() + ")");
    }
  }
  if (labels.size() != count)
    throw DataError(root.string() + ": agents have " + std::to_string(count) + " label probabilities, expected " +
                    std::to_string(labels.size()) + " (the l5kit labels)");
  for (std::string& l : labels) l = short_label(l);
  return labels;
}

using detail::ZarrArray;
using detail::ZarrField;

const ZarrField& label_field(const ZarrArray& agents) {
  const ZarrField* found = nullptr;
  for (const ZarrField& f : agents.fields())
    if (f.name == "label_probabilities") found = &f;
  if (!found || found->kind != 'f') throw DataError(agents.name() + ": no float field 'label_probabilities'");
  return *found;
}

// The three arrays of an l5kit zarr, the fields the reader uses and the label names; opened and
// checked in this order (the members'), so a broken file names its first problem.
struct L5kitZarr {
  explicit L5kitZarr(const std::filesystem::path& directory)
      : root(directory),
        scenes(ZarrArray::open((root / "scenes").string())),
        frames(ZarrArray::open((root / "frames").string())),
        agents(ZarrArray::open((root / "agents").string())),
        frame_interval(scenes.field("frame_index_interval", 'i', 2)),
        agent_interval(frames.field("agent_index_interval", 'i', 2)),
        timestamp(frames.field("timestamp", 'i', 1)),
        ego_translation(frames.field("ego_translation", 'f', 3)),
        ego_rotation(frames.field("ego_rotation", 'f', 9)),
        centroid(agents.field("centroid", 'f', 2)),
        extent(agents.field("extent", 'f', 3)),
        yaw(agents.field("yaw", 'f', 1)),
        velocity(agents.field("velocity", 'f', 2)),
        track_id(agents.field("track_id", 'u', 1)),
        label_probabilities(label_field(agents)),
        labels(read_labels(root, label_probabilities.count)) {}
  L5kitZarr(const L5kitZarr&) = delete;  // the fields refer into the arrays

  const std::filesystem::path root;
  const ZarrArray scenes, frames, agents;
  const ZarrField &frame_interval, &agent_interval, &timestamp, &ego_translation, &ego_rotation;
  const ZarrField &centroid, &extent, &yaw, &velocity, &track_id, &label_probabilities;
  const std::vector<std::string> labels;

  const std::uint8_t* frame(const std::vector<std::uint8_t>& rows, std::int64_t f) const {
    return rows.data() + static_cast<std::size_t>(f) * frames.itemsize();
  }
};

// dt: the median frame period, rounded to a millisecond (l5kit records at 10 Hz).
double median_frame_period(const L5kitZarr& z, const std::vector<std::uint8_t>& frame_rows, std::int64_t frame_count) {
  std::vector<std::int64_t> periods;
  for (std::int64_t f = 1; f < frame_count; ++f)
    periods.push_back(detail::field_int(z.frame(frame_rows, f), z.timestamp) -
                      detail::field_int(z.frame(frame_rows, f - 1), z.timestamp));
  double dt = 0.1;
  if (!periods.empty()) {
    std::nth_element(periods.begin(), periods.begin() + static_cast<std::ptrdiff_t>(periods.size() / 2), periods.end());
    const double median = static_cast<double>(periods[periods.size() / 2]) * 1e-9;
    if (median > 0) dt = std::round(median * 1000.0) / 1000.0;
  }
  return dt;
}

// One agent row as a state; every value must be finite. Its type is its most probable label's.
AgentState read_agent(const L5kitZarr& z, const std::uint8_t* arec, const std::string& awhere,
                      const std::vector<std::uint16_t>& type_of_label) {
  AgentState st;
  st.x = detail::field_double(arec, z.centroid, 0);
  st.y = detail::field_double(arec, z.centroid, 1);
  st.length = detail::field_double(arec, z.extent, 0);
  st.width = detail::field_double(arec, z.extent, 1);
  st.heading = detail::field_double(arec, z.yaw, 0);
  st.vx = detail::field_double(arec, z.velocity, 0);
  st.vy = detail::field_double(arec, z.velocity, 1);
  const std::pair<const char*, double> checks[] = {{"centroid", st.x}, {"centroid", st.y}, {"extent", st.length},
                                                   {"extent", st.width}, {"yaw", st.heading}, {"velocity", st.vx},
                                                   {"velocity", st.vy}};
  for (const auto& [field, v] : checks)
    if (!std::isfinite(v)) throw DataError(awhere + ": field '" + field + "' is not a finite number");
  std::size_t best = 0;
  double best_p = -1.0;
  for (std::size_t l = 0; l < z.labels.size(); ++l) {
    const double p = detail::field_double(arec, z.label_probabilities, l);
    if (!std::isfinite(p)) throw DataError(awhere + ": field 'label_probabilities' is not a finite number");
    if (p > best_p) best_p = p, best = l;
  }
  st.type = type_of_label[best];
  return st;
}

// The ego's pose from a frame row, with l5kit's ego extent; it has no velocity.
AgentState read_ego(const L5kitZarr& z, const std::uint8_t* frec, const std::string& fwhere, Recording& rec) {
  AgentState ego;
  ego.x = detail::field_double(frec, z.ego_translation, 0);
  ego.y = detail::field_double(frec, z.ego_translation, 1);
  ego.heading = std::atan2(detail::field_double(frec, z.ego_rotation, 3), detail::field_double(frec, z.ego_rotation, 0));
  ego.length = 4.869;  // l5kit's EGO_EXTENT_LENGTH / WIDTH
  ego.width = 1.852;
  ego.type = rec.intern_type("ego");
  if (!std::isfinite(ego.x) || !std::isfinite(ego.y) || !std::isfinite(ego.heading))
    throw DataError(fwhere + ": ego pose is not finite");
  return ego;
}

// Each track's observations, tracks in order of first appearance.
struct SceneObservations {
  std::unordered_map<std::uint64_t, std::size_t> track_of;  // track_id (UINT64_MAX: the ego) -> index
  std::vector<std::vector<Observation>> obs;
  std::vector<std::string> ids;

  std::vector<Observation>& track(std::uint64_t key, const std::string& id) {
    auto [it, fresh] = track_of.emplace(key, obs.size());
    if (fresh) {
      obs.emplace_back();
      ids.push_back(id);
    }
    return obs[it->second];
  }
};

// Frames [f0, f0 + rec.frame_count) (in frame_rows) and their agents [a_lo, a_hi) (in agent_rows)
// as observations; each frame's agents must continue the previous frame's.
SceneObservations collect_observations(const L5kitZarr& z, const std::vector<std::uint8_t>& frame_rows,
                                       const std::vector<std::uint8_t>& agent_rows, std::int64_t f0, std::int64_t a_lo,
                                       std::int64_t a_hi, bool include_ego, Recording& rec) {
  std::vector<std::uint16_t> type_of_label(z.labels.size());
  for (std::size_t l = 0; l < z.labels.size(); ++l) type_of_label[l] = rec.intern_type(z.labels[l]);
  SceneObservations so;
  std::int64_t expect = a_lo;
  for (std::int64_t f = 0; f < rec.frame_count; ++f) {
    const std::uint8_t* frec = z.frame(frame_rows, f);
    const std::int64_t lo = detail::field_int(frec, z.agent_interval, 0), hi = detail::field_int(frec, z.agent_interval, 1);
    const std::string fwhere = (z.root / "frames").string() + " row " + std::to_string(f0 + f);
    if (lo != expect || hi < lo || hi > a_hi)
      throw DataError(fwhere + ": agent_index_interval [" + std::to_string(lo) + ", " + std::to_string(hi) +
                      ") does not continue the previous frame's (expected to start at " + std::to_string(expect) + ")");
    expect = hi;
    for (std::int64_t a = lo; a < hi; ++a) {
      const std::uint8_t* arec = agent_rows.data() + static_cast<std::size_t>(a - a_lo) * z.agents.itemsize();
      const std::string awhere = (z.root / "agents").string() + " row " + std::to_string(a);
      const AgentState st = read_agent(z, arec, awhere, type_of_label);
      const std::uint64_t tid = detail::field_uint(arec, z.track_id);
      std::vector<Observation>& o = so.track(tid, std::to_string(tid));
      if (!o.empty() && o.back().frame == f)
        throw DataError(awhere + ": track_id " + std::to_string(tid) + " appears twice in frame " + std::to_string(f0 + f));
      o.push_back({f, st, true, true});
    }
    if (include_ego) {
      const AgentState ego = read_ego(z, frec, fwhere, rec);
      so.track(UINT64_MAX, "ego").push_back({f, ego, false, true});  // the ego has no velocity
    }
  }
  return so;
}

// Scene s as a recording; frame_count 0 (and no tracks) for a scene without frames.
Recording read_scene(const L5kitZarr& z, std::size_t s, const std::vector<std::uint8_t>& scene_rows,
                     const std::string& directory, bool include_ego) {
  const std::uint8_t* srec = scene_rows.data() + s * z.scenes.itemsize();
  const std::int64_t f0 = detail::field_int(srec, z.frame_interval, 0), f1 = detail::field_int(srec, z.frame_interval, 1);
  const std::string where = (z.root / "scenes").string() + " row " + std::to_string(s);
  if (f0 < 0 || f1 < f0 || static_cast<std::uint64_t>(f1) > z.frames.length())
    throw DataError(where + ": frame_index_interval [" + std::to_string(f0) + ", " + std::to_string(f1) + ") is outside the " +
                    std::to_string(z.frames.length()) + " frames");
  Recording rec;
  rec.source = directory;
  rec.format = "l5kit";
  rec.scene_id = "scene_" + std::to_string(s);
  rec.first_frame_id = f0;
  rec.frame_count = f1 - f0;
  if (rec.frame_count == 0) return rec;
  std::vector<std::uint8_t> frame_rows, agent_rows;
  z.frames.read(static_cast<std::size_t>(f0), static_cast<std::size_t>(f1), frame_rows);
  rec.dt = median_frame_period(z, frame_rows, rec.frame_count);
  const std::int64_t a_lo = detail::field_int(z.frame(frame_rows, 0), z.agent_interval, 0);
  const std::int64_t a_hi = detail::field_int(z.frame(frame_rows, rec.frame_count - 1), z.agent_interval, 1);
  if (a_lo < 0 || a_hi < a_lo || static_cast<std::uint64_t>(a_hi) > z.agents.length())
    throw DataError(where + ": its frames' agent_index_interval lies outside the " + std::to_string(z.agents.length()) + " agents");
  z.agents.read(static_cast<std::size_t>(a_lo), static_cast<std::size_t>(a_hi), agent_rows);

  const SceneObservations so = collect_observations(z, frame_rows, agent_rows, f0, a_lo, a_hi, include_ego, rec);
  SpanBudget spans(where);
  for (std::size_t t = 0; t < so.obs.size(); ++t)
    if (!so.obs[t].empty()) spans.track(so.ids[t], so.obs[t].front().frame, so.obs[t].back().frame, so.obs[t].size());
  spans.recording(0, rec.frame_count - 1);
  for (std::size_t t = 0; t < so.obs.size(); ++t) rec.tracks.push_back(assemble_track(so.ids[t], so.obs[t], rec.dt));
  finish_track_types(rec);
  rec.index_frames();
  return rec;
}

}  // namespace

std::vector<Recording> read_l5kit_zarr(const std::string& directory, bool include_ego) {
  const L5kitZarr z{std::filesystem::path(directory)};
  std::vector<std::uint8_t> scene_rows;
  z.scenes.read(0, z.scenes.length(), scene_rows);
  std::vector<Recording> out;
  for (std::size_t s = 0; s < z.scenes.length(); ++s) {
    Recording rec = read_scene(z, s, scene_rows, directory, include_ego);
    if (rec.frame_count > 0) out.push_back(std::move(rec));
  }
  if (out.empty()) throw DataError(directory + ": no scene with frames");
  return out;
}

}  // namespace catf::dataset
