// catf.read_tracks and catf.Tracks.
#include "tracks.h"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <map>
#include <optional>

#include "arrays.h"
#include "bindings.h"
#include "catf/dataset/readers.h"
#include "guards.h"

namespace py = pybind11;

namespace catf::python {

namespace {

constexpr const char* kFloatFields[] = {"x", "y", "heading", "vx", "vy", "length", "width"};

double field_of(const dataset::AgentState& s, int f) {
  const double v[] = {s.x, s.y, s.heading, s.vx, s.vy, s.length, s.width};
  return v[f];
}

// Every recording's type names in one list; types[r][t] is recording r's type t there.
std::vector<std::vector<std::int16_t>> merge_types(const std::vector<dataset::Recording>& recs, py::list& names) {
  std::map<std::string, std::int16_t> index;
  std::vector<std::vector<std::int16_t>> types;
  for (const dataset::Recording& r : recs) {
    types.emplace_back();
    for (const std::string& n : r.type_names) {
      const auto [it, fresh] = index.emplace(n, static_cast<std::int16_t>(index.size()));
      if (fresh) names.append(n);
      types.back().push_back(it->second);
    }
  }
  return types;
}

py::dict scene_dict(const dataset::Recording& r) {
  py::dict d;
  d["scene_id"] = r.scene_id;
  d["source"] = r.source;
  d["format"] = r.format;
  d["dt"] = r.dt;
  d["first_frame_id"] = r.first_frame_id;
  d["frame_count"] = r.frame_count;
  d["tracks"] = r.tracks.size();
  d["approximate_states"] = r.approximate_states;
  return d;
}

// Where the rows go: the arrays' buffers, filled with the GIL released.
struct Columns {
  double* floats[7];  // kFloatFields
  std::int64_t* frame;
  std::int32_t *scene, *track, *track_scene;
  std::int16_t *type, *track_type;
};

void fill(const std::vector<dataset::Recording>& recs, const std::vector<std::vector<std::int16_t>>& types,
          const Columns& c) {
  std::size_t row = 0, global = 0;
  for (std::size_t r = 0; r < recs.size(); ++r) {
    for (const dataset::Track& t : recs[r].tracks) {
      c.track_scene[global] = static_cast<std::int32_t>(r);
      c.track_type[global] = types[r].empty() ? 0 : types[r][t.type];
      for (std::size_t i = 0; i < t.states.size(); ++i) {
        if (!t.present[i]) continue;
        const dataset::AgentState& s = t.states[i];
        for (int f = 0; f < 7; ++f) c.floats[f][row] = field_of(s, f);
        c.frame[row] = recs[r].first_frame_id + t.first_frame + static_cast<std::int64_t>(i);
        c.scene[row] = static_cast<std::int32_t>(r);
        c.track[row] = static_cast<std::int32_t>(global);
        c.type[row] = types[r].empty() ? 0 : types[r][s.type];
        ++row;
      }
      ++global;
    }
  }
}

}  // namespace

Tracks make_tracks(std::string path, std::vector<dataset::Recording> recordings) {
  Tracks t;
  t.path = std::move(path);
  t.recordings = std::move(recordings);
  std::size_t tracks = 0;
  for (const dataset::Recording& r : t.recordings) {
    t.scenes.append(scene_dict(r));
    for (const dataset::Track& k : r.tracks) {
      t.rows += k.observed();
      t.track_ids.append(k.id);
      ++tracks;
    }
  }
  const auto types = merge_types(t.recordings, t.type_names);
  const auto n = static_cast<py::ssize_t>(t.rows);
  Columns columns;
  for (int f = 0; f < 7; ++f) {
    py::array_t<double> a(n);
    columns.floats[f] = a.mutable_data();
    t.fields[kFloatFields[f]] = a;
  }
  py::array_t<std::int64_t> frame(n);
  py::array_t<std::int32_t> scene(n), track(n), track_scene(static_cast<py::ssize_t>(tracks));
  py::array_t<std::int16_t> type(n), track_type(static_cast<py::ssize_t>(tracks));
  columns.frame = frame.mutable_data();
  columns.scene = scene.mutable_data();
  columns.track = track.mutable_data();
  columns.track_scene = track_scene.mutable_data();
  columns.type = type.mutable_data();
  columns.track_type = track_type.mutable_data();
  {
    py::gil_scoped_release release;
    fill(t.recordings, types, columns);
  }
  t.fields["frame_id"] = frame;
  t.fields["scene"] = scene;
  t.fields["track"] = track;
  t.fields["type"] = type;
  t.track_scene = track_scene;
  t.track_type = track_type;
  // Read-only: Predictor.predict reads the recordings, which editing these would not change.
  for (const auto& item : t.fields) make_read_only(py::reinterpret_borrow<py::array>(item.second));
  make_read_only(track_scene);
  make_read_only(track_type);
  return t;
}

void bind_tracks(py::module_& m) {
  py::class_<Tracks> c(m, "Tracks",
                       R"(Tracks read by catf.read_tracks: one row per observed state, one numpy array per field.

Fields (tracks.x, tracks["x"], tracks.fields): x, y (map-frame metres), heading (rad,
counter-clockwise from +x), vx, vy (m/s), length, width (m), all float64; frame_id (int64, the
file's frame number / time step); scene (int32, index into scenes); track (int32, index into
track_ids, over all scenes); type (int16, index into type_names). Rows run by scene, track, frame.)");
  c.def_property_readonly(
       "fields", [](const Tracks& t) { return t.fields.attr("copy")(); },
       "The arrays by name (a dict, e.g. for pandas.DataFrame).")
      .def_property_readonly(
          "scenes", [](const Tracks& t) { return t.scenes; },
          "One dict per scene: scene_id, source, format, dt (s per frame), first_frame_id, "
          "frame_count, tracks, approximate_states.")
      .def_property_readonly(
          "track_ids", [](const Tracks& t) { return t.track_ids; }, "Each track's id as written in the file.")
      .def_property_readonly(
          "track_scene", [](const Tracks& t) { return t.track_scene; }, "Each track's scene (int32).")
      .def_property_readonly(
          "track_type", [](const Tracks& t) { return t.track_type; },
          "Each track's most frequent type (int16, index into type_names).")
      .def_property_readonly(
          "type_names", [](const Tracks& t) { return t.type_names; }, "The agent types named in the file(s).")
      .def_property_readonly(
          "path", [](const Tracks& t) { return t.path; }, "The file or directory read.")
      .def(
          "__len__", [](const Tracks& t) { return t.rows; }, "Rows: observed states over all tracks.")
      .def("__getitem__",
           [](const Tracks& t, const std::string& name) {
             if (!t.fields.contains(name)) throw py::key_error(name);
             return t.fields[py::str(name)];
           })
      .def("__repr__", [](const Tracks& t) {
        return "<catf.Tracks '" + t.path + "': " + std::to_string(t.recordings.size()) + " scenes, " +
               std::to_string(py::len(t.track_ids)) + " tracks, " + std::to_string(t.rows) + " states>";
      });
  for (const char* name : {"x", "y", "heading", "vx", "vy", "length", "width", "frame_id", "scene", "track", "type"})
    c.def_property_readonly(
        name, [key = std::string(name)](const Tracks& t) { return t.fields[py::str(key)]; },
        (std::string("The ") + name + " of every row (see Tracks).").c_str());

  m.def(
      "read_tracks",
      [](const std::string& path, const std::optional<std::string>& format, bool l5kit_ego) {
        dataset::TrackReadOptions options;
        if (format) options.format = dataset::parse_track_format(*format);
        options.l5kit_ego = l5kit_ego;
        std::vector<dataset::Recording> recordings;
        {
          checked_path(path);
          py::gil_scoped_release release;
          recordings = dataset::read_tracks(path, options);
        }
        return make_tracks(path, std::move(recordings));
      },
      py::arg("path"), py::arg("format") = py::none(), py::arg("l5kit_ego") = false,
      R"(read_tracks(path, format=None, l5kit_ego=False) -> Tracks

Reads agent tracks: INTERACTION CSV (gzip too), CommonRoad XML (2018b and 2020a) or an l5kit zarr
directory. format: 'interaction', 'commonroad' or 'l5kit'; None detects it. l5kit_ego: add the
ego vehicle as a track 'ego'. Raises catf.DataError naming the file and the place.)");
  made_only_by(m.attr("Tracks"), "catf.read_tracks");
}

}  // namespace catf::python
