#include "nn/run.h"

#include <algorithm>
#include <exception>
#include <string>
#include <thread>

#include "catf/predictor/error.h"

namespace catf::predictor::internal {

namespace {

void check_features(const ModelConfig& c, const Features& f) {
  if (f.spec.history != c.history) throw PredictorError("features: history " + std::to_string(f.spec.history) +
                                                        " frames, the model reads " + std::to_string(c.history));
  if (f.spec.raster_size != (uses_raster(c.kind) ? c.raster_size : 0) ||
      (f.spec.raster_size > 0 && f.spec.raster_resolution != c.raster_resolution))
    throw PredictorError("features: raster size or resolution differs from the model's");
  if (f.spec.raster_size > 0 && f.spec.unknown_outside_map != c.unknown_outside_map)
    throw PredictorError(std::string("features: rasters ") + (f.spec.unknown_outside_map ? "with" : "without") +
                         " the unmapped colour, the model was trained " + (c.unknown_outside_map ? "with" : "without"));
}

// Rows [begin, end) of the agents (through `rows` when given) in batches, into xy and conf.
void run_rows(NetImpl& net, BatchBuilder& builder, const Features& f, std::size_t begin, std::size_t end,
              std::size_t batch, float* xy, float* conf, const std::vector<std::size_t>* rows) {
  const ModelConfig& c = net.config();
  const std::size_t K = static_cast<std::size_t>(c.hypotheses()), H = static_cast<std::size_t>(c.future);
  torch::InferenceMode guard;
  std::vector<std::size_t> ids;
  for (std::size_t at = begin; at < end; at += batch) {
    const std::size_t m = std::min(batch, end - at);
    ids.resize(m);
    for (std::size_t i = 0; i < m; ++i) ids[i] = rows ? (*rows)[at + i] : at + i;
    const Batch b = builder.build(f, ids.data(), m, false);
    const NetOutput out = net.forward_infer(b);
    const torch::Tensor traj = out.traj.contiguous();
    const torch::Tensor p = torch::softmax(out.logits, 1).contiguous();
    std::copy_n(traj.data_ptr<float>(), m * K * H * 2, xy + at * K * H * 2);
    std::copy_n(p.data_ptr<float>(), m * K, conf + at * K);
  }
}

}  // namespace

void run_network(NetImpl& net, std::vector<BatchBuilder>& builders, const Features& f, std::size_t batch,
                 std::vector<float>& xy, std::vector<float>& conf, const std::vector<std::size_t>* rows) {
  const ModelConfig& c = net.config();
  const std::size_t K = static_cast<std::size_t>(c.hypotheses()), H = static_cast<std::size_t>(c.future);
  check_features(c, f);
  const std::size_t n = rows ? rows->size() : f.count;
  xy.resize(n * K * H * 2);
  conf.resize(n * K);
  if (n == 0) return;
  if (builders.empty()) builders.resize(1);
  // A batch's rasters as floats and the backbone's activations take about 16 bytes a raster
  // byte: at most 1 GiB a batch (a model of 1024 x 1024 rasters asked 8 GiB at batch 256).
  const std::size_t per_agent = std::max<std::size_t>(1, 16 * f.raster_bytes());
  batch = std::clamp<std::size_t>(batch, 1, std::max<std::size_t>(1, (std::size_t{1} << 30) / per_agent));
  const bool was_training = net.is_training();
  net.eval();
  const int threads = torch::get_num_threads();
  const std::size_t parts = std::min({static_cast<std::size_t>(std::max(threads, 1)), builders.size(), std::max<std::size_t>(1, n / 64)});  // at least 64 agents a thread
  if (parts <= 1) {
    run_rows(net, builders[0], f, 0, n, batch, xy.data(), conf.data(), rows);
  } else {
    // Contiguous shares, each on its own thread with one intra-op thread.
    torch::set_num_threads(1);
    std::vector<std::exception_ptr> errors(parts);
    std::vector<std::thread> pool;
    for (std::size_t t = 0; t < parts; ++t)
      pool.emplace_back([&, t] {
        try {
          run_rows(net, builders[t], f, n * t / parts, n * (t + 1) / parts, batch, xy.data(), conf.data(), rows);
        } catch (...) {
          errors[t] = std::current_exception();
        }
      });
    for (std::thread& th : pool) th.join();
    torch::set_num_threads(threads);
    for (const std::exception_ptr& e : errors)
      if (e) std::rethrow_exception(e);
  }
  if (was_training) net.train();
}

}  // namespace catf::predictor::internal
