#include "nn/module_io.h"

#include <cstdint>
#include <sstream>
#include <vector>

#include "catf/predictor/error.h"

namespace catf::predictor::internal {

namespace nn = torch::nn;

namespace {

// A module's or an optimiser's archive as bytes.
template <typename Saved>
std::string archive_bytes(const Saved& saved) {
  torch::serialize::OutputArchive archive;
  saved.save(archive);
  std::ostringstream out;
  archive.save_to(out);
  return out.str();
}

// A module or an optimiser read from the archive in `bytes`; libtorch throws c10::Error where
// they are none or do not fit it.
template <typename Loaded>
void load_archive(Loaded& loaded, const std::string& bytes) {
  torch::serialize::InputArchive archive;
  std::istringstream in(bytes);
  archive.load_from(in);
  loaded.load(archive);
}

}  // namespace

std::string save_module(nn::Module& module) { return archive_bytes(module); }

void load_module(nn::Module& module, const std::string& bytes, const std::string& name) {
  // libtorch replaces each tensor with the archive's, whatever its shape: check the shapes.
  struct Expected {
    std::string key;
    std::vector<std::int64_t> sizes;
    caffe2::TypeMeta dtype;
  };
  std::vector<Expected> shapes;
  for (const auto& p : module.named_parameters()) shapes.push_back({p.key(), p.value().sizes().vec(), p.value().dtype()});
  for (const auto& b : module.named_buffers()) shapes.push_back({b.key(), b.value().sizes().vec(), b.value().dtype()});
  try {
    load_archive(module, bytes);
  } catch (const c10::Error& e) {
    throw PredictorError(name + ": the weights do not fit the model's configuration: " + e.what_without_backtrace());
  }
  std::size_t i = 0;
  const auto check = [&](const std::string& key, const torch::Tensor& t, bool parameter) {
    if (i >= shapes.size() || shapes[i].key != key || shapes[i].sizes != t.sizes().vec())
      throw PredictorError(name + ": the weights do not fit the model's configuration (tensor '" + key + "')");
    // The archive's offsets and strides are the file's word: a tensor must lie inside its
    // storage, each element once, and hold finite numbers.
    if (t.dtype() != shapes[i].dtype || !t.has_storage() || !t.is_contiguous())
      throw PredictorError(name + ": tensor '" + key + "' is not a dense array of the model's type");
    ++i;
    const std::int64_t capacity = static_cast<std::int64_t>(t.storage().nbytes() / t.element_size());
    if (t.storage_offset() < 0 || t.storage_offset() > capacity || t.numel() > capacity - t.storage_offset())
      throw PredictorError(name + ": tensor '" + key + "' lies outside its storage");
    // Weights are finite; a buffer may hold -inf (an attention mask), never NaN.
    if (t.is_floating_point() && t.numel() > 0 &&
        !(parameter ? torch::isfinite(t) : torch::logical_not(torch::isnan(t))).all().item<bool>())
      throw PredictorError(name + ": tensor '" + key + (parameter ? "' holds a NaN or an infinity" : "' holds a NaN"));
  };
  for (const auto& p : module.named_parameters()) check(p.key(), p.value(), true);
  for (const auto& b : module.named_buffers()) check(b.key(), b.value(), false);
}

std::string save_optimizer(const torch::optim::Optimizer& optimizer) { return archive_bytes(optimizer); }

void load_optimizer(torch::optim::Optimizer& optimizer, const std::string& bytes, const std::string& name) {
  try {
    load_archive(optimizer, bytes);
  } catch (const c10::Error& e) {
    throw PredictorError(name + ": cannot restore the optimiser: " + e.what_without_backtrace());
  }
}

}  // namespace catf::predictor::internal
