#include "feature_cache.h"

#include <cstring>

#include "catf/common/container.h"

namespace catf::predictor::internal {
namespace {

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "the feature cache stores arrays as little-endian");

// Version 3: the last section says what the entry was built from (versions 1 and 2 had no such
// section; their entries are rebuilt). With the neighbours' states (FeatureSpec::neighbours):
// one section more, before that one.
const ContainerFormat kFormat = {{'C', 'A', 'T', 'F', 'F', 'E', 'A', 'T'}, 3, 12, "feature cache"};
const ContainerFormat kFormatNeighbours = {{'C', 'A', 'T', 'F', 'F', 'E', 'A', 'T'}, 4, 13, "feature cache"};

std::string spec_text(const FeatureSpec& s, std::size_t count) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "count=%zu history=%d future=%d raster=%d resolution=%.17g partial=%d%s%s%s", count,
                s.history, s.future, s.raster_size, s.raster_resolution, s.partial_history ? 1 : 0,
                s.partial_future ? " gaps=1" : "", s.fill_history ? " filled=1" : "", s.unknown_outside_map ? " unmapped=1" : "");
  if (s.neighbours) std::strncat(buf, " neighbours=1", sizeof buf - std::strlen(buf) - 1);
  return buf;
}

template <class T>
std::string_view bytes_of(const std::vector<T>& v) {
  return {reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T)};
}

template <class T>
void read_array(std::string_view bytes, std::size_t n, std::vector<T>& out, const char* what, const std::string& name) {
  if (bytes.size() != n * sizeof(T)) throw Error(name + ": feature cache " + what + " has the wrong size");
  out.resize(n);
  if (n) std::memcpy(out.data(), bytes.data(), bytes.size());
}

void put_string(std::string& out, const std::string& s) {
  const std::uint32_t n = static_cast<std::uint32_t>(s.size());
  out.append(reinterpret_cast<const char*>(&n), 4);
  out += s;
}

std::string get_string(std::string_view bytes, std::size_t& at, const std::string& name) {
  std::uint32_t n = 0;
  if (at + 4 > bytes.size()) throw Error(name + ": feature cache strings are truncated");
  std::memcpy(&n, bytes.data() + at, 4);
  at += 4;
  if (n > bytes.size() - at) throw Error(name + ": feature cache strings are truncated");
  std::string s(bytes.substr(at, n));
  at += n;
  return s;
}

}  // namespace

std::string encode_part(const FilePart& p, const std::string& built_from) {
  const Features& f = p.features;
  std::string ids, recordings;
  for (std::size_t i = 0; i < f.count; ++i) {
    put_string(ids, f.scene_id[i]);
    put_string(ids, f.agent_id[i]);
  }
  for (const FilePart::Recording& r : p.recordings) {
    put_string(recordings, r.scene_id);
    recordings.append(reinterpret_cast<const char*>(&r.frame_count), 8);
  }
  const std::string spec = spec_text(f.spec, f.count);
  const std::string stats =
      std::to_string(p.positions) + " " + std::to_string(p.outside) + " " + std::to_string(p.longest);
  const std::string names = ids + recordings;
  std::vector<std::string_view> sections = {spec, bytes_of(f.history), bytes_of(f.raster), bytes_of(f.future),
                                            bytes_of(f.future_avail), bytes_of(f.pose), bytes_of(f.frame_id),
                                            bytes_of(p.recording), bytes_of(p.frame), names, stats};
  if (f.spec.neighbours) sections.push_back(bytes_of(f.neighbours));
  sections.push_back(built_from);
  return encode_sections(f.spec.neighbours ? kFormatNeighbours : kFormat, sections);
}

FilePart decode_part(const std::string& bytes, const FeatureSpec& spec, const std::string& built_from,
                     const std::string& name) {
  const std::vector<std::string_view> s = decode_sections(spec.neighbours ? kFormatNeighbours : kFormat, bytes, name);
  // An entry copied or renamed from another recording's, map's or options' has another origin.
  if (s.back() != built_from) throw Error(name + ": the feature cache entry was built from other inputs");
  FilePart p;
  Features& f = p.features;
  f.spec = spec;
  std::size_t count = 0;
  if (std::sscanf(std::string(s[0]).c_str(), "count=%zu", &count) != 1 || spec_text(spec, count) != s[0])
    throw Error(name + ": the feature cache is of another spec (" + std::string(s[0]) + ")");
  // The count is the file's word: it must match a section's size before it sizes anything.
  if (count != s[6].size() / sizeof(f.frame_id[0]))
    throw Error(name + ": feature cache count " + std::to_string(count) + " does not match its frame ids");
  f.count = count;
  const std::size_t T = static_cast<std::size_t>(spec.tokens()), H = static_cast<std::size_t>(spec.future);
  read_array(s[1], count * T * kStateSize, f.history, "history", name);
  if (spec.neighbours) read_array(s[11], count * T * kStateSize, f.neighbours, "neighbours", name);
  read_array(s[2], count * f.raster_bytes(), f.raster, "raster", name);
  read_array(s[3], count * H * 2, f.future, "future", name);
  read_array(s[4], count * H, f.future_avail, "future availability", name);
  read_array(s[5], count * 3, f.pose, "pose", name);
  read_array(s[6], count, f.frame_id, "frame ids", name);
  read_array(s[7], count, p.recording, "recordings", name);
  read_array(s[8], count, p.frame, "frames", name);
  f.map_id.assign(count, 0);
  std::size_t at = 0;
  for (std::size_t i = 0; i < count; ++i) {
    f.scene_id.push_back(get_string(s[9], at, name));
    f.agent_id.push_back(get_string(s[9], at, name));
  }
  while (at < s[9].size()) {
    FilePart::Recording r;
    r.scene_id = get_string(s[9], at, name);
    if (at + 8 > s[9].size()) throw Error(name + ": feature cache recordings are truncated");
    std::memcpy(&r.frame_count, s[9].data() + at, 8);
    at += 8;
    p.recordings.push_back(std::move(r));
  }
  long long longest = 0;
  if (std::sscanf(std::string(s[10]).c_str(), "%zu %zu %lld", &p.positions, &p.outside, &longest) != 3)
    throw Error(name + ": feature cache statistics are malformed");
  p.longest = longest;
  for (std::uint32_t r : p.recording)
    if (r >= p.recordings.size()) throw Error(name + ": feature cache sample of a recording it does not list");
  return p;
}

}  // namespace catf::predictor::internal
