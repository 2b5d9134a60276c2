// Joining separately trained models into one ensemble model file (ModelConfig::ensemble).
#include "catf/common/checksum.h"
#include "catf/common/json.h"
#include "catf/predictor/predictor.h"
#include "checkpoint.h"
#include "nn/ensemble_net.h"
#include "nn/module_io.h"
#include "nn/net.h"

namespace catf::predictor {

namespace {

// What must agree between members: everything but how the outputs are chosen and ranked, and
// the training-only settings that do not change the network.
std::string architecture(ModelConfig c) {
  c.mode_selection = "coverage";
  c.rank_confidences.clear();
  c.dropout = 0.0;
  c.partial_history = 0.0;
  c.map_crop = 0.0;
  c.batch = 1;
  c.learning_rate = 1.0;
  c.warmup_epochs = 0;
  return to_text(c);
}

}  // namespace

ModelConfig join_ensemble(const std::vector<std::string>& members, const std::string& out) {
  if (members.size() < 2 || members.size() > 16) throw PredictorError("an ensemble needs 2..16 members");
  std::vector<internal::CheckpointFile> files;
  std::vector<ModelConfig> configs;
  for (const std::string& path : members) {
    files.push_back(internal::read_checkpoint(path));
    configs.push_back(config_from_text(files.back().config, path));
    const ModelConfig& c = configs.back();
    internal::check_weights_fit(c, files.back(), path);
    if (c.ensemble != 1) throw PredictorError(path + ": is an ensemble already (join its members instead)");
    if (!is_transformer(c.kind) || c.decoder != "queries")
      throw PredictorError(path + ": an ensemble member needs a transformer kind with the queries decoder");
    if (architecture(c) != architecture(configs.front()))
      throw PredictorError(path + ": its configuration differs from " + members.front() +
                           "'s (members must share kind, inputs and layer sizes)");
  }
  ModelConfig config = configs.front();
  config.ensemble = static_cast<int>(members.size());
  config.mode_selection = "coverage";
  config.rank_confidences.clear();  // linear in the rank until catf calibrate measures them
  const std::shared_ptr<internal::NetImpl> net = internal::make_net(config);
  auto& ensemble = static_cast<internal::EnsembleNetImpl&>(*net);
  // Each member's checksum and the information its file holds (JSON its training wrote).
  json::Writer info;
  info.begin_object().key("ensemble_of").begin_array();
  for (std::size_t i = 0; i < members.size(); ++i) {
    internal::load_module(ensemble.member(i), files[i].weights, members[i]);
    info.begin_object().field("checksum", checksum_hex(internal::checkpoint_checksum(members[i]))).key("trained");
    info.raw(files[i].info.empty() ? "{}" : files[i].info).end_object();
  }
  internal::CheckpointFile file;
  file.config = to_text(config);
  file.info = info.end_array().end_object().take();
  file.weights = internal::save_module(*net);
  internal::write_checkpoint(out, file);
  return config;
}

ModelConfig ensemble_member(const std::string& path, int member, const std::string& out) {
  const internal::CheckpointFile file = internal::read_checkpoint(path);
  const ModelConfig config = config_from_text(file.config, path);
  if (config.ensemble < 2) throw PredictorError(path + ": is not an ensemble");
  if (member < 0 || member >= config.ensemble)
    throw PredictorError(path + ": has members 0.." + std::to_string(config.ensemble - 1) + ", not " + std::to_string(member));
  internal::check_weights_fit(config, file, path);
  const std::shared_ptr<internal::NetImpl> net = internal::make_net(config);
  internal::load_module(*net, file.weights, path);
  ModelConfig one = config;
  one.ensemble = 1;
  one.rank_confidences.clear();  // the pool's calibration is not the member's
  one.stay_probabilities.clear();
  one.confidences = "rank";
  one.top_confidences.clear();
  internal::CheckpointFile single;
  single.config = to_text(one);
  json::Writer info;
  info.begin_object().key("member_of").begin_object().field("checksum", checksum_hex(internal::checkpoint_checksum(path)));
  single.info = info.field("member", member).end_object().end_object().take();
  single.weights = internal::save_module(static_cast<internal::EnsembleNetImpl&>(*net).member(static_cast<std::size_t>(member)));
  internal::write_checkpoint(out, single);
  return one;
}

}  // namespace catf::predictor
