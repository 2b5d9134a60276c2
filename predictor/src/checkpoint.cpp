#include "checkpoint.h"

#include <cstring>
#include <fstream>
#include <sstream>

#include "catf/common/checksum.h"
#include "catf/common/file_io.h"
#include "catf/predictor/error.h"

namespace catf::predictor::internal {
namespace {

constexpr char kMagic[8] = {'C', 'A', 'T', 'F', 'M', 'O', 'D', 'L'};
constexpr int kSections = 5;

void put_u64(std::string& out, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

std::uint64_t get_u64(const std::string& s, std::size_t at) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(static_cast<unsigned char>(s[at + i])) << (8 * i);
  return v;
}

}  // namespace

std::string encode_checkpoint(const CheckpointFile& file) {
  std::string out(kMagic, sizeof kMagic);
  put_u64(out, file.version);
  put_u64(out, kSections);
  for (const std::string* s : {&file.config, &file.info, &file.state, &file.weights, &file.optimizer}) {
    put_u64(out, s->size());
    out += *s;
  }
  put_u64(out, fnv1a(out.data(), out.size()));
  return out;
}

CheckpointFile decode_checkpoint(const std::string& bytes, const std::string& name) {
  const auto fail = [&](const std::string& why) { return PredictorError(name + ": " + why); };
  if (bytes.size() < sizeof kMagic + 24 || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    throw fail(bytes.size() < sizeof kMagic ? "not a catf model file (too short)" : "not a catf model file (bad magic)");
  CheckpointFile file;
  const std::uint64_t version = get_u64(bytes, 8);
  if (version != kCheckpointVersion)
    throw fail("model file version " + std::to_string(version) + ", this catf reads version " +
               std::to_string(kCheckpointVersion));
  file.version = static_cast<std::uint32_t>(version);
  if (get_u64(bytes, 16) != kSections) throw fail("bad section count (corrupted?)");
  std::size_t at = 24;
  for (std::string* s : {&file.config, &file.info, &file.state, &file.weights, &file.optimizer}) {
    if (at + 8 > bytes.size()) throw fail("truncated model file");
    const std::uint64_t n = get_u64(bytes, at);
    at += 8;
    if (n > bytes.size() - at) throw fail("truncated model file");
    *s = bytes.substr(at, n);
    at += n;
  }
  if (at + 8 != bytes.size()) throw fail(at + 8 > bytes.size() ? "truncated model file" : "trailing bytes after the checksum");
  if (get_u64(bytes, at) != fnv1a(bytes.data(), at)) throw fail("checksum mismatch (corrupted model file)");
  return file;
}

void write_checkpoint(const std::string& path, const CheckpointFile& file) {
  try {
    catf::write_file_atomically(path, encode_checkpoint(file));
  } catch (const std::exception& e) {
    throw PredictorError(path + ": cannot write the model file: " + e.what());
  }
}

CheckpointFile read_checkpoint(const std::string& path) {
  return decode_checkpoint(read_file_as<PredictorError>(path, {std::size_t{4} << 30, "model file", false}), path);
}

}  // namespace catf::predictor::internal
