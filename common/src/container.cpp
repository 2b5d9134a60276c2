#include "catf/common/container.h"

#include <cstring>

#include "catf/common/checksum.h"

namespace catf {
namespace {

void put_u64(std::string& out, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

std::uint64_t get_u64(std::string_view s, std::size_t at) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(static_cast<unsigned char>(s[at + i])) << (8 * i);
  return v;
}

}  // namespace

std::string encode_sections(const ContainerFormat& format, const std::vector<std::string_view>& sections) {
  std::size_t total = 8 + 16 + 8 * sections.size() + 8;
  for (std::string_view s : sections) total += s.size();
  std::string out;
  out.reserve(total);
  out.append(format.magic, sizeof format.magic);
  put_u64(out, format.version);
  put_u64(out, sections.size());
  for (std::string_view s : sections) {
    put_u64(out, s.size());
    out.append(s.data(), s.size());
  }
  put_u64(out, fnv1a(out.data(), out.size()));
  return out;
}

std::vector<std::string_view> decode_sections(const ContainerFormat& format, std::string_view bytes,
                                              const std::string& name) {
  const std::string what = format.what;
  const auto fail = [&](const std::string& why) { return Error(name + ": " + why); };
  if (bytes.size() < sizeof format.magic || std::memcmp(bytes.data(), format.magic, sizeof format.magic) != 0)
    throw fail(bytes.size() < sizeof format.magic ? "not a catf " + what + " (too short)"
                                                  : "not a catf " + what + " (bad magic)");
  if (bytes.size() < sizeof format.magic + 24) throw fail("truncated " + what);
  const std::uint64_t version = get_u64(bytes, 8);
  if (version != format.version)
    throw fail(what + " version " + std::to_string(version) + ", this catf reads version " +
               std::to_string(format.version));
  if (get_u64(bytes, 16) != format.sections) throw fail("bad section count (corrupted?)");
  std::vector<std::string_view> sections;
  std::size_t at = 24;
  for (std::size_t k = 0; k < format.sections; ++k) {
    if (at + 8 > bytes.size()) throw fail("truncated " + what);
    const std::uint64_t n = get_u64(bytes, at);
    at += 8;
    if (n > bytes.size() - at) throw fail("truncated " + what);
    sections.push_back(bytes.substr(at, n));
    at += n;
  }
  if (at + 8 != bytes.size()) throw fail(at + 8 > bytes.size() ? "truncated " + what : "trailing bytes after the checksum");
  if (get_u64(bytes, at) != fnv1a(bytes.data(), at)) throw fail("checksum mismatch (corrupted " + what + ")");
  return sections;
}

}  // namespace catf
