// Trajectron (nn/trajectron_net.h): the encoders, the CVAE's two distributions over z, the GRU decoder and the ELBO.
#include "nn/trajectron_net.h"

#include <cmath>

#include "catf/predictor/error.h"

namespace catf::predictor::internal {

namespace nn = torch::nn;
using torch::Tensor;

namespace {

// The last hidden state of a (bidirectional: both directions') LSTM over x (B, T, in): (B, dirs x D).
Tensor last_hidden(nn::LSTM& lstm, const Tensor& x) {
  const Tensor h = std::get<0>(std::get<1>(lstm->forward(x)));  // (dirs, B, D)
  return h.permute({1, 0, 2}).flatten(1);
}

}  // namespace

TrajectronNetImpl::TrajectronNetImpl(const ModelConfig& c) : NetImpl(c) {
  const std::int64_t D = c.d_model, Z = c.modes;
  history_ = register_module("history", nn::LSTM(nn::LSTMOptions(kStateSize, D).batch_first(true)));
  edge_ = register_module("edge", nn::LSTM(nn::LSTMOptions(2 * kStateSize, D).batch_first(true)));
  future_ = register_module("future", nn::LSTM(nn::LSTMOptions(3, D).batch_first(true).bidirectional(true)));
  prior_ = register_module("prior", nn::Linear(2 * D, Z));
  posterior_ = register_module("posterior", nn::Linear(4 * D, Z));
  init_ = register_module("init", nn::Linear(2 * D + Z, 2 * D));
  gru_ = register_module("gru", nn::GRUCell(2 * D + Z + 2, 2 * D));
  out_ = register_module("out", nn::Linear(2 * D, 4));
}

Tensor TrajectronNetImpl::encode(const Batch& b) {
  if (!b.neighbours.defined()) throw PredictorError("this model needs the neighbours' states");
  const Tensor self = b.history * state_scale_;
  // The neighbours' mean relative state (scaled as the agent's own) and their count, per step.
  const Tensor count = b.neighbours.narrow(2, 6, 1);
  const Tensor mean = b.neighbours.narrow(2, 0, 6) / count.clamp_min(1.0) * state_scale_.narrow(0, 0, 6);
  const Tensor edge = torch::cat({self, mean, count * 0.2}, 2);
  return torch::cat({last_hidden(history_, self), last_hidden(edge_, edge)}, 1);
}

TrajectronNetImpl::Decoded TrajectronNetImpl::decode(const Batch& b, const Tensor& x) {
  const std::int64_t B = b.size(), Z = config_.modes, H = config_.future, X = x.size(1);
  const Tensor xz = torch::cat({x.unsqueeze(1).expand({B, Z, X}), torch::eye(Z).unsqueeze(0).expand({B, Z, Z})}, 2)
                        .reshape({B * Z, X + Z});
  Tensor h = torch::tanh(init_->forward(xz));
  // The displacement of the step before t+1: the velocity at t.
  Tensor delta = (b.history.select(1, b.history.size(1) - 1).narrow(1, 2, 2) * config_.dt)
                     .unsqueeze(1).expand({B, Z, 2}).reshape({B * Z, 2});
  std::vector<Tensor> deltas, log_sigmas;
  for (std::int64_t t = 0; t < H; ++t) {
    h = gru_->forward(torch::cat({xz, delta}, 1), h);
    const Tensor o = out_->forward(h);
    delta = delta + 0.2 * o.narrow(1, 0, 2);
    deltas.push_back(delta);
    log_sigmas.push_back(o.narrow(1, 2, 2).clamp(-4.0, 3.0));
  }
  Decoded d;
  d.mean = torch::stack(deltas, 1).cumsum(1).view({B, Z, H, 2});
  d.var = torch::exp(2.0 * torch::stack(log_sigmas, 1)).cumsum(1).view({B, Z, H, 2});
  return d;
}

NetOutput TrajectronNetImpl::forward_infer(const Batch& b) {
  const Tensor x = encode(b);
  return NetOutput{decode(b, x).mean, prior_->forward(x)};
}

Tensor TrajectronNetImpl::elbo_loss(const Batch& b) {
  if (!b.future.defined()) throw PredictorError("training needs features with futures");
  const Tensor x = encode(b);
  // q(z|x,y) reads the true future as per-step displacements (0 where a step or the one before is missing).
  const Tensor avail = b.future_avail;
  const Tensor prev = torch::cat({torch::zeros_like(b.future.narrow(1, 0, 1)), b.future.narrow(1, 0, b.future.size(1) - 1)}, 1);
  const Tensor prev_avail = torch::cat({torch::ones_like(avail.narrow(1, 0, 1)), avail.narrow(1, 0, avail.size(1) - 1)}, 1);
  const Tensor both = (avail * prev_avail).unsqueeze(2);
  const Tensor y = torch::cat({(b.future - prev) * both, both}, 2);
  const Tensor log_q = torch::log_softmax(posterior_->forward(torch::cat({x, last_hidden(future_, y)}, 1)), 1);
  const Tensor log_p = torch::log_softmax(prior_->forward(x), 1);
  const Decoded d = decode(b, x);
  const Tensor err = (d.mean - b.future.unsqueeze(1)).pow(2);
  const Tensor ll = ((-0.5 * (err / d.var + torch::log(2.0 * M_PI * d.var))).sum(3) * avail.unsqueeze(1)).sum(2);  // (B, Z)
  const Tensor q = log_q.exp();
  const Tensor elbo = (q * ll).sum(1) - (q * (log_q - log_p)).sum(1);
  if (config_.information_weight == 0.0) return -elbo;
  // I(x; z) under p over the batch: the entropy of the mean p(z|x) less the mean entropy.
  const Tensor p = log_p.exp(), mean = p.mean(0);
  const Tensor information = -(mean * torch::log(mean + 1e-12)).sum() + (p * log_p).sum(1).mean();
  return -elbo - config_.information_weight * information;
}

}  // namespace catf::predictor::internal
