#include "checkpoint.h"

#include <cstring>
#include <fstream>

#include "catf/common/container.h"
#include "catf/common/file_io.h"
#include "catf/predictor/error.h"

namespace catf::predictor::internal {
namespace {

const ContainerFormat kFormat = {{'C', 'A', 'T', 'F', 'M', 'O', 'D', 'L'}, kCheckpointVersion, 5, "model file"};

}  // namespace

std::string encode_checkpoint(const CheckpointFile& file) {
  ContainerFormat format = kFormat;
  format.version = file.version;
  return encode_sections(format, {file.config, file.info, file.state, file.weights, file.optimizer});
}

CheckpointFile decode_checkpoint(const std::string& bytes, const std::string& name) {
  const std::vector<std::string_view> s = decode_sections_as<PredictorError>(kFormat, bytes, name);
  CheckpointFile file;
  file.config = s[0];
  file.info = s[1];
  file.state = s[2];
  file.weights = s[3];
  file.optimizer = s[4];
  return file;
}

void write_checkpoint(const std::string& path, const CheckpointFile& file) {
  try {
    catf::write_file_atomically(path, encode_checkpoint(file));
  } catch (const std::exception& e) {
    throw PredictorError(path + ": cannot write the model file: " + e.what());
  }
}

std::string read_checkpoint_bytes(const std::string& path) {
  // The magic first: a device or a huge file of something else is refused at once, not after
  // reading up to the 4 GiB limit.
  char magic[sizeof kFormat.magic] = {};
  std::ifstream in(path, std::ios::binary);
  if (in.read(magic, sizeof magic) && std::memcmp(magic, kFormat.magic, sizeof magic) != 0)
    throw PredictorError(path + ": not a catf model file (bad magic)");
  return read_file_as<PredictorError>(path, {std::size_t{4} << 30, "model file", false});
}

std::uint64_t checkpoint_checksum(const std::string& path) {
  const std::string bytes = read_checkpoint_bytes(path);
  decode_checkpoint(bytes, path);  // validates it, the checksum included
  std::uint64_t sum = 0;
  for (int i = 0; i < 8; ++i) sum |= static_cast<std::uint64_t>(static_cast<unsigned char>(bytes[bytes.size() - 8 + i])) << (8 * i);
  return sum;
}

CheckpointFile read_checkpoint(const std::string& path) {
  return decode_checkpoint(read_checkpoint_bytes(path), path);
}

void check_weights_fit(const ModelConfig& c, const CheckpointFile& file, const std::string& path) {
  double weights = 0.0;
  if (is_transformer(c.kind))  // each encoder layer: attention 4 D^2, feed-forward 2 D ffn
    weights += static_cast<double>(c.layers) * c.d_model * (4.0 * c.d_model + 2.0 * c.ffn) * c.ensemble;
  if (c.kind == ModelKind::Mtp) weights += static_cast<double>(c.mtp_hidden) * c.modes * (2.0 * c.future + 1.0);
  if (4.0 * weights <= static_cast<double>(file.weights.size())) return;
  throw PredictorError(path + ": its configuration needs at least " + std::to_string(static_cast<long long>(weights)) +
                       " weights (" + std::to_string(static_cast<long long>(4.0 * weights)) + " bytes) but the file holds " +
                       std::to_string(file.weights.size()) + " bytes of weights: a damaged or forged model file");
}

}  // namespace catf::predictor::internal
