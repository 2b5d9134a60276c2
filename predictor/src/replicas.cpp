#include "replicas.h"

#include <exception>
#include <thread>

#include "losses.h"
#include "nn/dropout.h"

namespace catf::predictor::internal {

Replicas::Replicas(std::shared_ptr<NetImpl> master, int count) : builders_(static_cast<std::size_t>(count)) {
  nets_.push_back(std::move(master));
  for (int r = 1; r < count; ++r) nets_.push_back(make_net(nets_[0]->config()));
  sync();
}

void Replicas::sync() {
  torch::NoGradGuard no_grad;
  const auto params = nets_[0]->parameters();
  const auto buffers = nets_[0]->buffers();
  for (std::size_t r = 1; r < nets_.size(); ++r) {
    const auto p = nets_[r]->parameters();
    for (std::size_t i = 0; i < p.size(); ++i) p[i].copy_(params[i]);
    const auto b = nets_[r]->buffers();
    for (std::size_t i = 0; i < b.size(); ++i) b[i].copy_(buffers[i]);
  }
}

void Replicas::train(bool on) {
  for (const auto& net : nets_) net->train(on);
}

StepLoss Replicas::forward_backward(const Features& features, const std::size_t* rows, std::size_t n,
                                    const std::vector<const feasibility::SignedDistanceField*>& sdfs,
                                    std::uint64_t seed, std::size_t first_share, std::size_t total_shares) {
  // Shares of at least 2 rows (batch normalisation needs them); fewer for small batches.
  if (total_shares == 0) total_shares = nets_.size();
  const std::size_t all_used = std::max<std::size_t>(1, std::min<std::size_t>(total_shares, n / 2));
  const std::size_t used = first_share >= all_used ? 0 : std::min(nets_.size(), all_used - first_share);
  std::vector<StepLoss> losses(used);
  std::vector<std::exception_ptr> errors(used);
  const auto run = [&](std::size_t r) {
    try {
      const std::size_t g = first_share + r;
      const std::size_t begin = n * g / all_used, end = n * (g + 1) / all_used;
      NetImpl& net = *nets_[r];
      seed_dropout(seed * 0x9E3779B97F4A7C15ull + g);
      if (r > 0) net.zero_grad();
      const Batch b = builders_[r].build(features, rows + begin, end - begin, true);
      builders_[r].cut_histories(net.config().partial_history, seed * 0xBF58476D1CE4E5B9ull + g,
                                 static_cast<std::int64_t>(end - begin));
      builders_[r].crop_maps(net.config().map_crop, seed * 0x94D049BB133111EBull + g, static_cast<std::int64_t>(end - begin),
                             net.config().raster_resolution);
      const LossTerms t = compute_loss(net, b, sdfs);
      const double w = static_cast<double>(end - begin) / static_cast<double>(n);
      (t.total * w).backward();
      losses[r] = {t.total.item<double>() * w, t.nll.item<double>() * w,
                   t.offroad.defined() ? t.offroad.item<double>() * w : 0.0};
    } catch (...) {
      errors[r] = std::current_exception();
    }
  };
  std::vector<std::thread> threads;
  for (std::size_t r = 1; r < used; ++r) threads.emplace_back(run, r);
  if (used > 0) run(0);
  for (std::thread& t : threads) t.join();
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
  // The whole batch's gradient: the sum of the weighted shares' gradients.
  if (used > 1) {
    torch::NoGradGuard no_grad;
    const auto master = nets_[0]->parameters();
    for (std::size_t r = 1; r < used; ++r) {
      const auto p = nets_[r]->parameters();
      for (std::size_t i = 0; i < p.size(); ++i) {
        if (!p[i].grad().defined()) continue;
        if (!master[i].grad().defined()) master[i].mutable_grad() = p[i].grad().clone();
        else master[i].mutable_grad().add_(p[i].grad());
      }
    }
  }
  StepLoss sum;
  for (const StepLoss& l : losses) {
    sum.total += l.total;
    sum.nll += l.nll;
    sum.offroad += l.offroad;
  }
  return sum;
}

}  // namespace catf::predictor::internal
