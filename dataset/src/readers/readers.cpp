#include "catf/dataset/readers.h"

#include <algorithm>
#include <filesystem>

#include "io_util.h"

namespace catf::dataset {

TrackFormat parse_track_format(const std::string& name) {
  if (name == "interaction" || name == "csv") return TrackFormat::Interaction;
  if (name == "commonroad" || name == "xml") return TrackFormat::CommonRoad;
  if (name == "l5kit" || name == "zarr") return TrackFormat::L5kit;
  throw DataError("unknown track format '" + name + "' (interaction, commonroad, l5kit)");
}

const char* track_format_name(TrackFormat format) {
  switch (format) {
    case TrackFormat::Interaction: return "interaction";
    case TrackFormat::CommonRoad: return "commonroad";
    case TrackFormat::L5kit: return "l5kit";
    default: return "auto";
  }
}

TrackFormat detect_track_format(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw DataError(path + ": no such file or directory");
  if (fs::is_directory(path, ec)) {
    if (fs::exists(fs::path(path) / "agents" / ".zarray", ec) || fs::exists(fs::path(path) / ".zgroup", ec))
      return TrackFormat::L5kit;
    throw DataError(path + ": a directory that is not a zarr group (no .zgroup, no agents/.zarray)");
  }
  std::string name = fs::path(path).filename().string();
  std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (name.size() > 3 && name.compare(name.size() - 3, 3, ".gz") == 0) name.resize(name.size() - 3);
  const std::string ext = fs::path(name).extension().string();
  if (ext == ".xml") return TrackFormat::CommonRoad;
  if (ext == ".csv") return TrackFormat::Interaction;
  // Otherwise by content (decompressed when it is gzip).
  const std::string head = rethrow_as<DataError>([&] { return read_head(path, 512, {kMaxTextBytes, "tracks file"}); });
  if (head.find("<commonRoad") != std::string::npos) return TrackFormat::CommonRoad;
  const std::string first = head.substr(0, head.find('\n'));
  if (first.find("track_id") != std::string::npos && first.find("frame_id") != std::string::npos) return TrackFormat::Interaction;
  throw DataError(path + ": cannot tell the track format (use .csv, .xml or a .zarr directory, or give the format)");
}

std::vector<Recording> read_tracks(const std::string& path, const TrackReadOptions& options) {
  const TrackFormat format = options.format == TrackFormat::Auto ? detect_track_format(path) : options.format;
  switch (format) {
    case TrackFormat::Interaction: return read_interaction_csv(path);
    case TrackFormat::CommonRoad: return {read_commonroad(path)};
    case TrackFormat::L5kit: return read_l5kit_zarr(path, options.l5kit_ego);
    default: break;
  }
  throw DataError(path + ": unknown track format");
}

}  // namespace catf::dataset
