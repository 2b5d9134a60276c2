// A recording file's features on disk (internal): the checksummed container (catf/common) with
// the spec, the arrays of Features, each sample's recording and local frame, and the
// recordings' names and lengths (what a split needs without the tracks).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "catf/predictor/features.h"

namespace catf::predictor::internal {

struct FilePart {
  Features features;
  std::vector<std::uint32_t> recording;  // per sample: the recording of the file it comes from
  std::vector<std::int64_t> frame;       // per sample: its local frame t
  struct Recording {
    std::string scene_id;
    std::int64_t frame_count = 0;
  };
  std::vector<Recording> recordings;
  // Observed positions of the file's tracks, and how many lie outside the map's extent.
  std::size_t positions = 0, outside = 0;
  std::int64_t longest = 0;  // the most consecutive frames any track is observed in
};

// `built_from`: what the entry is built from (the cache key's text: the format version, the map's
// and the tracks' checksums, the feature spec and the sampling), stored in the entry.
std::string encode_part(const FilePart& part, const std::string& built_from);
// Throws catf::Error naming `name` when the bytes are not a well-formed cache of `spec`, or were
// built from anything but `built_from` (an entry under another entry's name).
FilePart decode_part(const std::string& bytes, const FeatureSpec& spec, const std::string& built_from,
                     const std::string& name);

}  // namespace catf::predictor::internal
