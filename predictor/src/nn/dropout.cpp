#include "nn/dropout.h"

#include "catf/common/random.h"

namespace catf::predictor::internal {

using torch::Tensor;

namespace {

// Each thread's dropout stream: a SplitMix64 state advanced by every mask drawn.
thread_local std::uint64_t t_dropout_state = 0x853c49e6748fea9bull;

// Inverted dropout whose mask comes from the calling thread's stream: deterministic per thread
// (so data-parallel copies on their own threads repeat exactly) and about 10x cheaper than
// drawing each element from libtorch's shared Mersenne Twister.
struct Dropout : public torch::autograd::Function<Dropout> {
  static Tensor forward(torch::autograd::AutogradContext* ctx, const Tensor& x, double p) {
    Tensor mask = torch::empty(x.sizes(), x.options());
    float* m = mask.data_ptr<float>();
    const std::int64_t n = mask.numel();
    const std::uint64_t threshold = static_cast<std::uint64_t>(p * 4294967296.0);
    const float keep = static_cast<float>(1.0 / (1.0 - p));
    std::uint64_t state = splitmix64(t_dropout_state);
    for (std::int64_t i = 0; i < n; i += 2) {
      const std::uint64_t r = splitmix64(state);
      m[i] = (r & 0xffffffffull) < threshold ? 0.0f : keep;
      if (i + 1 < n) m[i + 1] = (r >> 32) < threshold ? 0.0f : keep;
    }
    ctx->save_for_backward({mask});
    return x * mask;
  }
  static torch::autograd::tensor_list backward(torch::autograd::AutogradContext* ctx,
                                               torch::autograd::tensor_list grad) {
    return {grad[0] * ctx->get_saved_variables()[0], Tensor()};
  }
};

}  // namespace

void seed_dropout(std::uint64_t seed) { t_dropout_state = seed; }

Tensor apply_dropout(const Tensor& x, double p, bool training) {
  if (!(p > 0.0) || !training) return x;
  return Dropout::apply(x.contiguous(), p);
}

}  // namespace catf::predictor::internal
