// The ensemble network (joining model files into one ensemble's file: ../ensemble.cpp).
#pragma once

#include <cstddef>
#include <memory>
#include <vector>

#include "nn/net.h"

namespace catf::predictor::internal {

// ModelConfig::ensemble members of one configuration; inference pools their hypotheses (each
// member's confidences divided by their number) and chooses K of them by coverage.
class EnsembleNetImpl : public NetImpl {
 public:
  explicit EnsembleNetImpl(const ModelConfig& c);
  NetOutput forward_train(const Batch& batch) override;  // throws: members are trained alone
  NetOutput forward_infer(const Batch& batch) override;
  NetOutput forward_hypotheses(const Batch& batch) override;
  NetImpl& member(std::size_t i) { return *members_.at(i); }

 private:
  std::vector<std::shared_ptr<NetImpl>> members_;
};

}  // namespace catf::predictor::internal
