// catf.Tracks: recordings read by catf.read_tracks, kept as C++ (for Predictor.predict) and
// offered as one numpy array per field, one row per observed state.
#pragma once

#include <pybind11/pybind11.h>

#include <string>
#include <vector>

#include "catf/dataset/tracks.h"

namespace catf::python {

struct Tracks {
  std::string path;
  std::vector<dataset::Recording> recordings;  // one per scene
  pybind11::dict fields;                       // name -> array, one row per observed state
  pybind11::list scenes, track_ids, type_names;
  pybind11::object track_scene, track_type;  // per track: its scene, its most frequent type
  std::size_t rows = 0;
};

// Builds the arrays (the GIL held for allocation only).
Tracks make_tracks(std::string path, std::vector<dataset::Recording> recordings);

}  // namespace catf::python
