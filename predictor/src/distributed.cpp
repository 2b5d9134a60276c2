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
  try {
    through_flat(tensors, [&](std::vector<torch::Tensor>& flat) { impl_->group->allreduce(flat)->wait(impl_->timeout); });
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

void all_reduce_gradients(Group& group, const std::vector<torch::Tensor>& params, std::vector<double>& scalars,
                          torch::Tensor& flat) {
  // One float buffer: every gradient (zeros where absent), a has-gradient flag per parameter,
  // then the scalars.
  torch::NoGradGuard no_grad;
  std::int64_t total = static_cast<std::int64_t>(params.size() + scalars.size());
  for (const torch::Tensor& p : params) total += p.numel();
  if (!flat.defined() || flat.numel() != total) flat = torch::empty({total}, torch::kFloat);
  std::int64_t at = 0;
  for (const torch::Tensor& p : params) {
    torch::Tensor part = flat.narrow(0, at, p.numel());
    if (p.grad().defined()) part.copy_(p.grad().detach().flatten());
    else part.zero_();
    at += p.numel();
  }
  float* f = flat.data_ptr<float>() + at;
  for (std::size_t i = 0; i < params.size(); ++i) f[i] = params[i].grad().defined() ? 1.0f : 0.0f;
  for (std::size_t i = 0; i < scalars.size(); ++i) f[params.size() + i] = static_cast<float>(scalars[i]);
  std::vector<torch::Tensor> buffer = {flat};
  group.all_reduce_sum(buffer);
  const float* had = flat.data_ptr<float>() + at;
  at = 0;
  for (std::size_t i = 0; i < params.size(); ++i) {
    torch::Tensor p = params[i];
    const torch::Tensor g = flat.narrow(0, at, p.numel()).view_as(p);
    at += p.numel();
    if (had[i] == 0.0f) p.mutable_grad() = torch::Tensor();
    else if (p.grad().defined()) p.mutable_grad().copy_(g);
    else p.mutable_grad() = g.clone();
  }
  for (std::size_t i = 0; i < scalars.size(); ++i) scalars[i] = had[params.size() + i];
}

}  // namespace catf::predictor::internal
