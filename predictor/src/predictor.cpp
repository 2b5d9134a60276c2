// Inference: loading model files and running the networks (libtorch).
#include "catf/predictor/predictor.h"

#include <dlfcn.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <cstdlib>
#include <mutex>
#include <exception>
#include <thread>

#include "checkpoint.h"
#include "forecast.h"
#include "nn/module_io.h"
#include "nn/net.h"
#include "nn/run.h"
#include "stationary.h"

namespace catf::predictor {

struct Predictor::Impl {
  ModelInfo info;
  std::shared_ptr<internal::NetImpl> net;  // null for the constant-velocity baseline
  std::mutex mutex;
  std::vector<internal::BatchBuilder> builders;  // one per inference thread, reused
  std::vector<float> xy, conf;
};

Predictor::Predictor(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Predictor::Predictor(Predictor&&) noexcept = default;
Predictor& Predictor::operator=(Predictor&&) noexcept = default;
Predictor::~Predictor() = default;

ModelInfo read_model_info(const std::string& path) {
  const internal::CheckpointFile file = internal::read_checkpoint(path);
  ModelInfo info;
  info.path = path;
  info.version = file.version;
  info.config = config_from_text(file.config, path);
  info.trained = file.info;
  return info;
}

std::string bundled_model_path(const std::string& name) {
  const std::string file = name.size() > 5 && name.compare(name.size() - 5, 5, ".catf") == 0 ? name : name + ".catf";
  std::vector<std::filesystem::path> places;
  if (const char* dir = std::getenv("CATF_MODEL_DIR"); dir && *dir) places.emplace_back(dir);
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&bundled_model_path), &info) && info.dli_fname) {
    std::error_code ec;
    const std::filesystem::path lib = std::filesystem::canonical(info.dli_fname, ec).parent_path();
    places.push_back(lib / "../share/catf/models");  // PREFIX/lib/libcatf_predictor.so
    places.push_back(lib / "../../data/models");     // build/lib in a checkout
  }
  std::string looked;
  for (const std::filesystem::path& dir : places) {
    std::error_code ec;
    const std::filesystem::path p = (dir / file).lexically_normal();
    if (std::filesystem::exists(p, ec)) return p.string();
    looked += (looked.empty() ? "" : ", ") + p.string();
  }
  throw PredictorError("no bundled model '" + name + "' (looked in " + looked + "; CATF_MODEL_DIR sets where)");
}

std::string model_path(const std::string& name) {
  std::error_code ec;
  if (name.find('/') != std::string::npos || std::filesystem::exists(name, ec)) return name;
  try {
    return bundled_model_path(name);  // a bare name: a bundled model
  } catch (const PredictorError& e) {
    throw PredictorError("no model '" + name + "': not a file, and " + e.what());
  }
}

Predictor Predictor::load_default() { return load(bundled_model_path(kDefaultModel)); }

Predictor Predictor::load(const std::string& path) {
  const internal::CheckpointFile file = internal::read_checkpoint(path);
  auto impl = std::make_unique<Impl>();
  impl->info.path = path;
  impl->info.version = file.version;
  impl->info.config = config_from_text(file.config, path);
  impl->info.trained = file.info;
  if (impl->info.config.kind == ModelKind::ConstantVelocity) return Predictor(std::move(impl));
  internal::check_weights_fit(impl->info.config, file, path);
  impl->net = internal::make_net(impl->info.config);
  internal::load_module(*impl->net, file.weights, path);
  impl->net->eval();
  return Predictor(std::move(impl));
}

Predictor Predictor::constant_velocity(int history, int future) {
  auto impl = std::make_unique<Impl>();
  impl->info.path = "cv";
  impl->info.config = make_config(ModelKind::ConstantVelocity, "cpu");
  impl->info.config.history = history;
  impl->info.config.future = future;
  validate(impl->info.config);
  impl->info.trained = "{}";
  return Predictor(std::move(impl));
}

Predictor Predictor::untrained(const ModelConfig& config, std::uint64_t seed) {
  if (config.kind == ModelKind::ConstantVelocity) return constant_velocity(config.history, config.future);
  auto impl = std::make_unique<Impl>();
  impl->info.path = "untrained";
  impl->info.config = config;
  impl->info.trained = "{}";
  {
    // Seeded from `seed`, leaving libtorch's global generator as the caller had it. The
    // generator's mutex is held only around its own calls: the initialisers lock it themselves.
    auto generator = at::detail::getDefaultCPUGenerator();
    at::Tensor state;
    {
      std::lock_guard<std::mutex> lock(generator.mutex());
      state = generator.get_state();
      generator.set_current_seed(seed);
    }
    impl->net = internal::make_net(config);
    std::lock_guard<std::mutex> lock(generator.mutex());
    generator.set_state(state);
  }
  impl->net->eval();
  return Predictor(std::move(impl));
}

std::size_t Predictor::parameters() const { return impl_->net ? impl_->net->parameter_count() : 0; }

std::vector<double> Predictor::loss_weights() const {
  if (!impl_->net || !is_transformer(impl_->net->config().kind) || impl_->net->config().ensemble > 1) return {};
  torch::NoGradGuard no_grad;
  if (impl_->net->config().offroad_weight > 0.0) return {1.0, impl_->net->config().offroad_weight};  // fixed
  const torch::Tensor w = torch::exp(-2.0 * impl_->net->log_sigma.to(torch::kDouble));
  return {w[0].item<double>(), w[1].item<double>()};
}

double Predictor::parameter_l2() const {
  if (!impl_->net) return 0.0;
  torch::NoGradGuard no_grad;
  double sum = 0.0;
  for (const torch::Tensor& p : impl_->net->parameters()) sum += p.to(torch::kDouble).pow(2).sum().item<double>();
  return std::sqrt(sum);
}

std::uint64_t model_checksum(const std::string& path) {
  return internal::checkpoint_checksum(path);
}

const ModelConfig& Predictor::config() const { return impl_->info.config; }
const ModelInfo& Predictor::info() const { return impl_->info; }
FeatureSpec Predictor::feature_spec() const { return FeatureSpec::of(impl_->info.config, false); }

namespace {

void run(Predictor::Impl& impl, const Features& features, std::vector<float>& xy, std::vector<float>& conf,
         std::size_t batch) {
  const ModelConfig& c = impl.info.config;
  if (!impl.net) {
    internal::constant_velocity(features, static_cast<std::size_t>(c.future), xy, conf);
    return;
  }
  impl.builders.resize(static_cast<std::size_t>(std::max(1, torch::get_num_threads())));
  internal::run_network(*impl.net, impl.builders, features, batch, xy, conf);
}

}  // namespace

void Predictor::predict_agent_frame(const Features& features, std::vector<float>& xy, std::vector<float>& conf,
                                    std::size_t batch) const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  run(*impl_, features, xy, conf, batch);
}

std::vector<AgentForecast> Predictor::predict(const Features& features, std::size_t batch) const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  run(*impl_, features, impl_->xy, impl_->conf, batch);
  return internal::forecasts_from(features, impl_->xy, impl_->conf, static_cast<std::size_t>(config().hypotheses()),
                                  static_cast<std::size_t>(config().future));
}

ModelConfig with_selection(const ModelConfig& config, const std::vector<std::string>& selection) {
  if (selection.empty()) return config;
  std::string text = to_text(config);
  for (const std::string& kv : selection) {
    if (kv == "stay=0" || kv == "stay=1" || kv == "confidences=rank" || kv == "confidences=calibrated" ||
        kv.rfind("jitter=", 0) == 0)
      continue;  // what calibrate_ranks measures, not the configuration's
    const std::size_t eq = kv.find('=');
    const std::string key = kv.substr(0, eq);
    // One setting a line in the config text: a line break would smuggle in another key.
    if (eq == std::string::npos || kv.find_first_of("\r\n") != std::string::npos ||
        (key != "merge_radius" && key != "coverage_cap_moving" && key != "coverage_temperature" && key != "stationary_speed" &&
         key != "history_fill" && key != "first_output" && key != "confidence_adapt"))
      throw PredictorError("calibration may set merge_radius, coverage_cap_moving, coverage_temperature, first_output, "
                           "stationary_speed, history_fill or confidence_adapt (KEY=VALUE), "
                           "stay=0|1, confidences=rank|calibrated or jitter=M, not '" + kv + "'");
    text += kv + "\n";
  }
  return config_from_text(text, "the calibration's settings");
}

std::vector<double> calibrate_ranks(const std::string& path, const Features& features, const std::string& out,
                                    std::size_t batch, const std::vector<std::string>& selection) {
  internal::CheckpointFile file = internal::read_checkpoint(path);
  // stay=0|1 and confidences=rank|calibrated say what to measure; the other keys go into the
  // configuration first.
  bool stay = true;
  std::string confidences = "calibrated";
  double jitter = 0.0;
  std::vector<std::string> settings;
  for (const std::string& kv : selection) {
    if (kv.rfind("jitter=", 0) == 0) {
      char* end = nullptr;
      jitter = std::strtod(kv.c_str() + 7, &end);
      if (*end || !(jitter >= 0.0 && jitter <= 1.0)) throw PredictorError("calibration: jitter must be 0..1 m, not '" + kv + "'");
    } else if (kv == "stay=0" || kv == "stay=1")
      stay = kv == "stay=1";
    else if (kv == "confidences=rank" || kv == "confidences=calibrated")
      confidences = kv.substr(kv.find('=') + 1);
    else
      settings.push_back(kv);
  }
  ModelConfig config = with_selection(config_from_text(file.config, path), settings);
  // With jitter, a second copy of the samples whose histories onboard perception would have
  // measured (docs/cli.md, catf calibrate): stopped cars then look slower or faster than they are.
  Features jittered;
  if (jitter > 0.0) {
    jittered = features;
    jittered.append(internal::with_jitter(features, jitter, 1));
  }
  const Features& samples = jitter > 0.0 ? jittered : features;
  if (!is_transformer(config.kind) || config.decoder != "queries")
    throw PredictorError(path + ": rank calibration needs a model with the queries decoder");
  config.mode_selection = "coverage";
  config.rank_confidences.clear();
  config.stay_probabilities.clear();
  if (stay) config.stay_probabilities = internal::measure_stay_probabilities(samples, config.dt);
  config.confidences = "mass";  // measured here; calibrated below
  config.top_confidences.clear();
  internal::check_weights_fit(config, file, path);
  const std::shared_ptr<internal::NetImpl> net = internal::make_net(config);
  internal::load_module(*net, file.weights, path);
  std::vector<internal::BatchBuilder> builders(static_cast<std::size_t>(std::max(1, torch::get_num_threads())));
  std::vector<float> xy, conf;
  internal::run_network(*net, builders, samples, batch, xy, conf);
  const std::size_t K = static_cast<std::size_t>(config.modes), H = static_cast<std::size_t>(config.future);
  config.rank_confidences = internal::rank_confidences(samples, xy, K, H);
  config.confidences = confidences;
  if (confidences == "calibrated") config.top_confidences = internal::top_confidences(samples, xy, conf, K, H, config.dt);
  validate(config);
  file.config = to_text(config);
  file.state.clear();
  file.optimizer.clear();
  internal::write_checkpoint(out, file);
  return config.rank_confidences;
}

}  // namespace catf::predictor
