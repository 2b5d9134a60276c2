// RankGroup (catf/predictor/rank_group.h) over the training's internal::Group.
#include "catf/predictor/rank_group.h"

#include <cstdint>
#include <vector>

#include "distributed.h"

namespace catf::predictor {

struct RankGroup::Impl {
  explicit Impl(const DistributedOptions& options) : group(options) {}
  internal::Group group;
};

RankGroup::RankGroup(const DistributedOptions& options) : impl_(std::make_unique<Impl>(options)) {}

RankGroup::~RankGroup() = default;

void RankGroup::all_reduce_sum(float* data, std::size_t n) {
  std::vector<torch::Tensor> one = {torch::from_blob(data, {static_cast<std::int64_t>(n)}, torch::kFloat32)};
  impl_->group.all_reduce_sum(one);
}

}  // namespace catf::predictor
