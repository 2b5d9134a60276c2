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
      const nlohmann::json j = nlohmann::json::parse(read_file_as<DataError>(attrs.string(), {std::size_t{64} << 20, "zarr attributes"}));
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

}  // namespace

std::vector<Recording> read_l5kit_zarr(const std::string& directory, bool include_ego) {
  const std::filesystem::path root(directory);
  using detail::ZarrArray;
  const ZarrArray scenes = ZarrArray::open((root / "scenes").string());
  const ZarrArray frames = ZarrArray::open((root / "frames").string());
  const ZarrArray agents = ZarrArray::open((root / "agents").string());
  const detail::ZarrField& f_interval = scenes.field("frame_index_interval", 'i', 2);
  const detail::ZarrField& f_agents = frames.field("agent_index_interval", 'i', 2);
  const detail::ZarrField& f_ts = frames.field("timestamp", 'i', 1);
  const detail::ZarrField& f_ego_t = frames.field("ego_translation", 'f', 3);
  const detail::ZarrField& f_ego_r = frames.field("ego_rotation", 'f', 9);
  const detail::ZarrField& f_centroid = agents.field("centroid", 'f', 2);
  const detail::ZarrField& f_extent = agents.field("extent", 'f', 3);
  const detail::ZarrField& f_yaw = agents.field("yaw", 'f', 1);
  const detail::ZarrField& f_velocity = agents.field("velocity", 'f', 2);
  const detail::ZarrField& f_track = agents.field("track_id", 'u', 1);
  std::size_t n_labels = 0;
  const detail::ZarrField* f_labels = nullptr;
  for (const detail::ZarrField& f : agents.fields())
    if (f.name == "label_probabilities") f_labels = &f, n_labels = f.count;
  if (!f_labels || f_labels->kind != 'f') throw DataError(agents.name() + ": no float field 'label_probabilities'");
  const std::vector<std::string> labels = read_labels(root, n_labels);

  std::vector<std::uint8_t> scene_rows, frame_rows, agent_rows;
  scenes.read(0, scenes.length(), scene_rows);
  std::vector<Recording> out;
  for (std::size_t s = 0; s < scenes.length(); ++s) {
    const std::uint8_t* srec = scene_rows.data() + s * scenes.itemsize();
    const std::int64_t f0 = detail::field_int(srec, f_interval, 0), f1 = detail::field_int(srec, f_interval, 1);
    const std::string where = (root / "scenes").string() + " row " + std::to_string(s);
    if (f0 < 0 || f1 < f0 || static_cast<std::uint64_t>(f1) > frames.length())
      throw DataError(where + ": frame_index_interval [" + std::to_string(f0) + ", " + std::to_string(f1) + ") is outside the " +
                      std::to_string(frames.length()) + " frames");
    Recording rec;
    rec.source = directory;
    rec.format = "l5kit";
    rec.scene_id = "scene_" + std::to_string(s);
    rec.first_frame_id = f0;
    rec.frame_count = f1 - f0;
    if (rec.frame_count == 0) continue;
    frames.read(static_cast<std::size_t>(f0), static_cast<std::size_t>(f1), frame_rows);
    // dt: the median frame period, rounded to a millisecond (l5kit records at 10 Hz).
    std::vector<std::int64_t> periods;
    for (std::int64_t f = 1; f < rec.frame_count; ++f)
      periods.push_back(detail::field_int(frame_rows.data() + static_cast<std::size_t>(f) * frames.itemsize(), f_ts) -
                        detail::field_int(frame_rows.data() + static_cast<std::size_t>(f - 1) * frames.itemsize(), f_ts));
    rec.dt = 0.1;
    if (!periods.empty()) {
      std::nth_element(periods.begin(), periods.begin() + static_cast<std::ptrdiff_t>(periods.size() / 2), periods.end());
      const double median = static_cast<double>(periods[periods.size() / 2]) * 1e-9;
      if (median > 0) rec.dt = std::round(median * 1000.0) / 1000.0;
    }
    const std::int64_t a_lo = detail::field_int(frame_rows.data(), f_agents, 0);
    const std::int64_t a_hi = detail::field_int(frame_rows.data() + static_cast<std::size_t>(rec.frame_count - 1) * frames.itemsize(), f_agents, 1);
    if (a_lo < 0 || a_hi < a_lo || static_cast<std::uint64_t>(a_hi) > agents.length())
      throw DataError(where + ": its frames' agent_index_interval lies outside the " + std::to_string(agents.length()) + " agents");
    agents.read(static_cast<std::size_t>(a_lo), static_cast<std::size_t>(a_hi), agent_rows);

    std::vector<std::uint16_t> type_of_label(labels.size());
    for (std::size_t l = 0; l < labels.size(); ++l) type_of_label[l] = rec.intern_type(labels[l]);
    std::unordered_map<std::uint64_t, std::size_t> track_of;
    struct Obs {
      std::int64_t frame;
      AgentState state;
    };
    std::vector<std::vector<Obs>> obs;
    std::vector<std::string> ids;
    std::int64_t expect = a_lo;
    for (std::int64_t f = 0; f < rec.frame_count; ++f) {
      const std::uint8_t* frec = frame_rows.data() + static_cast<std::size_t>(f) * frames.itemsize();
      const std::int64_t lo = detail::field_int(frec, f_agents, 0), hi = detail::field_int(frec, f_agents, 1);
      const std::string fwhere = (root / "frames").string() + " row " + std::to_string(f0 + f);
      if (lo != expect || hi < lo || hi > a_hi)
        throw DataError(fwhere + ": agent_index_interval [" + std::to_string(lo) + ", " + std::to_string(hi) +
                        ") does not continue the previous frame's (expected to start at " + std::to_string(expect) + ")");
      expect = hi;
      for (std::int64_t a = lo; a < hi; ++a) {
        const std::uint8_t* arec = agent_rows.data() + static_cast<std::size_t>(a - a_lo) * agents.itemsize();
        const std::string awhere = (root / "agents").string() + " row " + std::to_string(a);
        AgentState st;
        st.x = detail::field_double(arec, f_centroid, 0);
        st.y = detail::field_double(arec, f_centroid, 1);
        st.length = detail::field_double(arec, f_extent, 0);
        st.width = detail::field_double(arec, f_extent, 1);
        st.heading = detail::field_double(arec, f_yaw, 0);
        st.vx = detail::field_double(arec, f_velocity, 0);
        st.vy = detail::field_double(arec, f_velocity, 1);
        const std::pair<const char*, double> checks[] = {{"centroid", st.x}, {"centroid", st.y}, {"extent", st.length},
                                                         {"extent", st.width}, {"yaw", st.heading}, {"velocity", st.vx},
                                                         {"velocity", st.vy}};
        for (const auto& [field, v] : checks)
          if (!std::isfinite(v)) throw DataError(awhere + ": field '" + field + "' is not a finite number");
        std::size_t best = 0;
        double best_p = -1.0;
        for (std::size_t l = 0; l < labels.size(); ++l) {
          const double p = detail::field_double(arec, *f_labels, l);
          if (!std::isfinite(p)) throw DataError(awhere + ": field 'label_probabilities' is not a finite number");
          if (p > best_p) best_p = p, best = l;
        }
        st.type = type_of_label[best];
        const std::uint64_t tid = detail::field_uint(arec, f_track);
        auto [it, fresh] = track_of.emplace(tid, obs.size());
        if (fresh) {
          obs.emplace_back();
          ids.push_back(std::to_string(tid));
        }
        std::vector<Obs>& o = obs[it->second];
        if (!o.empty() && o.back().frame == f)
          throw DataError(awhere + ": track_id " + std::to_string(tid) + " appears twice in frame " + std::to_string(f0 + f));
        o.push_back(Obs{f, st});
      }
      if (include_ego) {
        AgentState ego;
        ego.x = detail::field_double(frec, f_ego_t, 0);
        ego.y = detail::field_double(frec, f_ego_t, 1);
        ego.heading = std::atan2(detail::field_double(frec, f_ego_r, 3), detail::field_double(frec, f_ego_r, 0));
        ego.length = 4.869;  // l5kit's EGO_EXTENT_LENGTH / WIDTH
        ego.width = 1.852;
        ego.type = rec.intern_type("ego");
        if (!std::isfinite(ego.x) || !std::isfinite(ego.y) || !std::isfinite(ego.heading))
          throw DataError(fwhere + ": ego pose is not finite");
        auto [it, fresh] = track_of.emplace(UINT64_MAX, obs.size());
        if (fresh) {
          obs.emplace_back();
          ids.push_back("ego");
        }
        obs[it->second].push_back(Obs{f, ego});
      }
    }
    for (std::size_t t = 0; t < obs.size(); ++t) {
      std::vector<Observation> observations;
      for (const Obs& o : obs[t]) observations.push_back({o.frame, o.state, ids[t] != "ego", true});  // the ego has no velocity
      rec.tracks.push_back(assemble_track(ids[t], observations, rec.dt));
    }
    finish_track_types(rec);
    rec.index_frames();
    out.push_back(std::move(rec));
  }
  if (out.empty()) throw DataError(directory + ": no scene with frames");
  return out;
}

}  // namespace catf::dataset
