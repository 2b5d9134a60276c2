// The model file container (no libtorch here): magic "CATFMODL", a version, five sections
// (configuration text, information JSON, training state text, weights, optimiser state), each a
// little-endian u64 length and its bytes, then an FNV-1a 64 checksum of everything before it.
// Written to a temporary name beside the target and renamed into place.
#pragma once

#include <cstdint>
#include <string>

#include "catf/predictor/config.h"

namespace catf::predictor::internal {

constexpr std::uint32_t kCheckpointVersion = 1;

struct CheckpointFile {
  std::uint32_t version = kCheckpointVersion;
  std::string config;     // to_text(ModelConfig)
  std::string info;       // JSON: what was trained on, for how long, the best validation metrics
  std::string state;      // training state (resume): epochs, records; empty in a best-model file
  std::string weights;    // the network's torch archive
  std::string optimizer;  // the optimiser's torch archive (resume only)
};

std::string encode_checkpoint(const CheckpointFile& file);
// Throws PredictorError naming `name` on a bad magic, version, length or checksum.
CheckpointFile decode_checkpoint(const std::string& bytes, const std::string& name);

void write_checkpoint(const std::string& path, const CheckpointFile& file);
CheckpointFile read_checkpoint(const std::string& path);
// The file's bytes as read, before decode_checkpoint checks them (to hand them on).
std::string read_checkpoint_bytes(const std::string& path);
// The checksum a valid file ends with (throws as read_checkpoint).
std::uint64_t checkpoint_checksum(const std::string& path);

// Before a network is built from a file: the weights its configuration needs at least (its
// transformer encoder's, MTP's head; 4 bytes each) must be in the file's weights section, so a
// configuration that asks for gigabytes in a small file is refused before anything is allocated.
// Throws PredictorError naming `path`.
void check_weights_fit(const ModelConfig& config, const CheckpointFile& file, const std::string& path);

}  // namespace catf::predictor::internal
