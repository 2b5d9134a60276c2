#include "distributed.h"

// libtorch declares its Gloo process group only under this switch (Debian builds it with Gloo).
#define USE_C10D_GLOO 1
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>

#include "catf/predictor/error.h"

namespace catf::predictor::internal {

struct Group::Impl {
  c10::intrusive_ptr<c10d::Store> store;
  c10::intrusive_ptr<c10d::ProcessGroupGloo> group;
  std::chrono::milliseconds timeout{0};
  std::vector<c10::intrusive_ptr<c10d::Work>> pending;  // sums started, not yet waited for
};

namespace {

std::string message(const std::exception& e) {
  if (const auto* c = dynamic_cast<const c10::Error*>(&e)) return c->what_without_backtrace();
  return e.what();
}

// Gloo's device: the interface named by GLOO_SOCKET_IFNAME; else, with the master on this
// machine's loopback (every rank here), the loopback; else the address this machine's hostname
// resolves to, as torch.distributed does.
std::shared_ptr<gloo::transport::Device> device_for(const DistributedOptions& o) {
  if (const char* ifname = std::getenv("GLOO_SOCKET_IFNAME"); ifname && *ifname)
    return c10d::ProcessGroupGloo::createDeviceForInterface(ifname);
  if (o.master_addr == "localhost" || o.master_addr.rfind("127.", 0) == 0)
    return c10d::ProcessGroupGloo::createDeviceForHostname(o.master_addr);
  return c10d::ProcessGroupGloo::createDefaultDevice();
}

}  // namespace

Group::Group(const DistributedOptions& o) : impl_(std::make_unique<Impl>()), rank_(o.rank), world_(o.world_size) {
  if (o.world_size < 2 || o.rank < 0 || o.rank >= o.world_size)
    throw PredictorError("distributed training: rank " + std::to_string(o.rank) + " of a world of " +
                         std::to_string(o.world_size));
  impl_->timeout = std::chrono::milliseconds(static_cast<std::int64_t>(o.timeout_s * 1000.0));
  const std::string master = o.master_addr + ":" + std::to_string(o.master_port);
  char within[64];
  std::snprintf(within, sizeof within, " within %g s", o.timeout_s);
  const std::string missing = o.rank == 0 ? "the other ranks did not all join at " + master + within
                                          : "rank 0 was not reachable at " + master + within;
  try {
    c10d::TCPStoreOptions s;
    s.port = static_cast<std::uint16_t>(o.master_port);
    s.isServer = o.rank == 0;
    s.numWorkers = static_cast<std::size_t>(o.world_size);
    s.waitWorkers = true;
    s.timeout = impl_->timeout;
    impl_->store = c10::make_intrusive<c10d::TCPStore>(o.master_addr, s);
    auto options = c10d::ProcessGroupGloo::Options::create();
    options->timeout = impl_->timeout;
    options->threads = 1;  // one collective at a time; more threads would take the cores' time
    options->devices.push_back(device_for(o));
    impl_->group = c10::make_intrusive<c10d::ProcessGroupGloo>(impl_->store, o.rank, o.world_size, options);
  } catch (const std::exception& e) {
    throw PredictorError(where() + ": " + missing + " (" + message(e) + ")");
  }
}

Group::~Group() = default;

std::string Group::where() const { return "rank " + std::to_string(rank_) + " of " + std::to_string(world_); }

namespace {

// Runs `collective` on one flat tensor holding `tensors` (of one dtype), then copies the result
// back; a single contiguous tensor is used in place.
template <typename Collective>
void through_flat(std::vector<torch::Tensor>& tensors, Collective collective) {
  torch::NoGradGuard no_grad;
  if (tensors.size() == 1 && tensors[0].is_contiguous()) {
    std::vector<torch::Tensor> one = {tensors[0].detach()};
    collective(one);
    return;
  }
  std::vector<torch::Tensor> flat;
  for (const torch::Tensor& t : tensors) flat.push_back(t.detach().flatten());
  flat = {torch::cat(flat)};
  collective(flat);
  std::int64_t at = 0;
  for (torch::Tensor& t : tensors) {
    t.detach().copy_(flat[0].narrow(0, at, t.numel()).view_as(t));
    at += t.numel();
  }
}

}  // namespace

void Group::all_reduce_sum(std::vector<torch::Tensor>& tensors) {
  through_flat(tensors, [&](std::vector<torch::Tensor>& flat) {
    start_sum(flat[0]);
    wait_sums();
  });
}

void Group::start_sum(const torch::Tensor& flat) {
  std::vector<torch::Tensor> one = {flat.detach()};
  try {
    impl_->pending.push_back(impl_->group->allreduce(one));
  } catch (const std::exception& e) {
    throw PredictorError(where() + ": lost a peer during an all-reduce: " + message(e));
  }
}

void Group::wait_sums() {
  std::vector<c10::intrusive_ptr<c10d::Work>> pending;
  pending.swap(impl_->pending);
  try {
    for (const auto& work : pending) work->wait(impl_->timeout);
  } catch (const std::exception& e) {
    throw PredictorError(where() + ": lost a peer during an all-reduce: " + message(e));
  }
}

void Group::broadcast(std::vector<torch::Tensor>& tensors) {
  // One collective per dtype present.
  std::map<c10::ScalarType, std::vector<torch::Tensor>> by_type;
  for (const torch::Tensor& t : tensors) by_type[t.scalar_type()].push_back(t);
  try {
    for (auto& [type, group] : by_type)
      through_flat(group, [&](std::vector<torch::Tensor>& flat) { impl_->group->broadcast(flat)->wait(impl_->timeout); });
  } catch (const std::exception& e) {
    throw PredictorError(where() + ": lost a peer during a broadcast: " + message(e));
  }
}

std::string Group::share(const std::string& key, const std::string& bytes) {
  try {
    if (rank_ == 0) impl_->store->set("catf/" + key, std::vector<std::uint8_t>(bytes.begin(), bytes.end()));
    const std::vector<std::uint8_t> got = impl_->store->get("catf/" + key);
    return std::string(got.begin(), got.end());
  } catch (const std::exception& e) {
    throw PredictorError(where() + ": did not receive '" + key + "' from rank 0: " + message(e));
  }
}

bool Group::any(bool flag) {
  std::vector<torch::Tensor> t = {torch::full({1}, flag ? 1.0f : 0.0f)};
  all_reduce_sum(t);
  return t[0].item<double>() > 0.0;
}

GradientReducer::GradientReducer(Group& group, std::vector<torch::Tensor> params, std::size_t bucket_bytes,
                                 std::size_t scalars)
    : group_(group), params_(std::move(params)), scalars_(scalars) {
  // Buckets from the last parameter to the first: roughly the order their gradients are ready
  // in. bucket_bytes 0: a single bucket.
  const std::size_t n = params_.size();
  bucket_of_.assign(n, 0);
  std::vector<std::int64_t> offset(n, 0), floats;
  for (std::size_t k = n; k-- > 0;) {
    const std::int64_t numel = params_[k].numel();
    const bool full = !floats.empty() && bucket_bytes > 0 && floats.back() > 0 &&
                      static_cast<std::size_t>(floats.back() + numel) * sizeof(float) > bucket_bytes;
    if (floats.empty() || full) {
      floats.push_back(0);
      size_.push_back(0);
    }
    bucket_of_[k] = floats.size() - 1;
    offset[k] = floats.back();
    floats.back() += numel;
    ++size_.back();
  }
  // The last bucket (the first parameters, whose gradients come last) also carries a
  // has-gradient flag per parameter and the scalars, known only after the backward pass: it
  // waits for finish() (one more thing to come), and a step with one bucket is one collective.
  if (floats.empty()) floats.push_back(0), size_.push_back(0);
  const std::int64_t tail = floats.back();
  floats.back() += static_cast<std::int64_t>(n + scalars_);
  ++size_.back();
  for (std::int64_t f : floats) buckets_.push_back(torch::zeros({f}, torch::kFloat));
  for (std::size_t k = 0; k < n; ++k)
    slices_.push_back(buckets_[bucket_of_[k]].narrow(0, offset[k], params_[k].numel()).view(params_[k].sizes()));
  tail_ = buckets_.back().narrow(0, tail, static_cast<std::int64_t>(n + scalars_));
  filled_.assign(n, false);
  left_ = size_;
  for (std::size_t k = 0; k < n; ++k)  // a frozen parameter gets no gradient, hence no hook: finish() sends its zeros
    if (params_[k].requires_grad())
      hooks_.emplace_back(k, params_[k].register_hook([this, k](const torch::Tensor& grad) { gradient_ready(k, grad); }));
}

GradientReducer::~GradientReducer() {
  for (const auto& [k, hook] : hooks_) params_[k].remove_hook(hook);
}

void GradientReducer::arm(bool overlap) {
  armed_ = overlap;
  filled_.assign(params_.size(), false);
  left_ = size_;
  sent_ = 0;
  to_come_ = hooks_.size();
}

void GradientReducer::gradient_ready(std::size_t k, const torch::Tensor& grad) {
  if (!armed_) return;
  if (filled_[k]) throw PredictorError("distributed training: a parameter's gradient arrived twice in one step");
  torch::NoGradGuard no_grad;
  slices_[k].copy_(grad);
  filled_[k] = true;
  --to_come_;
  if (--left_[bucket_of_[k]] == 0) send_ready();
}

void GradientReducer::send_ready() {
  for (; sent_ < buckets_.size() && left_[sent_] == 0; ++sent_) {
    group_.start_sum(buckets_[sent_]);
    sent_early_ += armed_ && to_come_ > 0;
    ++sent_total_;
  }
}

void GradientReducer::finish(std::vector<double>& scalars) {
  torch::NoGradGuard no_grad;
  armed_ = false;
  const std::size_t n = params_.size();
  for (std::size_t k = 0; k < n; ++k) {  // gradients not seen by a hook: absent here, or summed after
    if (filled_[k]) continue;
    if (params_[k].grad().defined()) slices_[k].copy_(params_[k].grad());
    else slices_[k].zero_();
    filled_[k] = true;
    --left_[bucket_of_[k]];
  }
  if (scalars.size() != scalars_) throw PredictorError("distributed training: the step's scalars changed in number");
  float* f = tail_.data_ptr<float>();
  for (std::size_t k = 0; k < n; ++k) f[k] = params_[k].grad().defined() ? 1.0f : 0.0f;
  for (std::size_t i = 0; i < scalars.size(); ++i) f[n + i] = static_cast<float>(scalars[i]);
  --left_.back();
  send_ready();
  group_.wait_sums();
  for (std::size_t k = 0; k < n; ++k) {
    torch::Tensor p = params_[k];
    if (f[k] == 0.0f) p.mutable_grad() = torch::Tensor();
    else if (p.grad().defined()) p.mutable_grad().copy_(slices_[k]);
    else p.mutable_grad() = slices_[k].clone();
  }
  for (std::size_t i = 0; i < scalars.size(); ++i) scalars[i] = f[n + i];
}

}  // namespace catf::predictor::internal
