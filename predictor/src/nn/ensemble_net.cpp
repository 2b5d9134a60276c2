#include "nn/ensemble_net.h"

#include <cmath>
#include <string>

#include "catf/predictor/error.h"
#include "coverage.h"

namespace catf::predictor::internal {

using torch::Tensor;

EnsembleNetImpl::EnsembleNetImpl(const ModelConfig& c) : NetImpl(c) {
  ModelConfig one = c;
  one.ensemble = 1;
  for (int i = 0; i < c.ensemble; ++i)
    members_.push_back(register_module("member" + std::to_string(i), make_net(one)));
}

NetOutput EnsembleNetImpl::forward_train(const Batch&) {
  throw PredictorError("an ensemble is not trained as one: train its members, then join them with catf ensemble");
}

NetOutput EnsembleNetImpl::forward_hypotheses(const Batch& b) {
  std::vector<Tensor> traj, logp;
  const double share = std::log(static_cast<double>(members_.size()));
  for (const std::shared_ptr<NetImpl>& m : members_) {
    const NetOutput out = m->forward_hypotheses(b);
    traj.push_back(out.traj);
    logp.push_back(torch::log_softmax(out.logits, 1) - share);
  }
  return NetOutput{torch::cat(traj, 1), torch::cat(logp, 1)};
}

NetOutput EnsembleNetImpl::forward_infer(const Batch& b) {
  return select_modes_by_coverage(forward_hypotheses(b), config_.modes, coverage_options(b, config_));
}

}  // namespace catf::predictor::internal
