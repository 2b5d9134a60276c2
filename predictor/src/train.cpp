// Training (libtorch): losses, the off-road autograd function, the epoch loop, checkpoints.
#include "catf/predictor/train.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <numeric>
#include <sstream>

#include "catf/common/csv.h"
#include "catf/common/random.h"
#include "checkpoint.h"
#include "forecast.h"
#include "losses.h"
#include "nn.h"
#include "replicas.h"

namespace catf::predictor {

namespace internal {

using torch::Tensor;

// ---------------------------------------------------------------- losses

Tensor nll_loss(const Tensor& traj, const Tensor& logits, const Tensor& gt, const Tensor& avail) {
  // Eq. 6 with unit variances: -log sum_k c_k exp(-1/2 sum_t avail_t |p_kt - g_t|^2), log-sum-exp.
  const Tensor err = ((traj - gt.unsqueeze(1)).pow(2).sum(-1) * avail.unsqueeze(1)).sum(-1);  // (B, K)
  return -(torch::log_softmax(logits, 1) - 0.5 * err).logsumexp(1);                          // (B)
}

namespace {

// The feasibility part's hinge relu(d + margin) on map-frame waypoints, d the signed distance to
// the drivable area; its gradient is the SDF's (bilinear, exact for the interpolant).
struct OffroadHinge : public torch::autograd::Function<OffroadHinge> {
  static Tensor forward(torch::autograd::AutogradContext* ctx, const Tensor& points,
                        const std::vector<const feasibility::SignedDistanceField*>* sdfs,
                        const std::vector<std::uint16_t>* map_id, double margin) {
    const Tensor p = points.contiguous();
    const std::int64_t B = p.size(0), M = p.size(1);
    Tensor value = torch::zeros({B, M});
    Tensor grad = torch::zeros({B, M, 2});
    const float* in = p.data_ptr<float>();
    float* v = value.data_ptr<float>();
    float* g = grad.data_ptr<float>();
    for (std::int64_t b = 0; b < B; ++b) {
      const std::uint16_t id = (*map_id)[static_cast<std::size_t>(b)];
      const feasibility::SignedDistanceField* sdf = id < sdfs->size() ? (*sdfs)[id] : nullptr;
      if (!sdf) continue;
      sdf->hinge(in + b * M * 2, static_cast<std::size_t>(M), static_cast<float>(margin), v + b * M, g + b * M * 2);
    }
    ctx->save_for_backward({grad});
    return value;
  }
  static torch::autograd::tensor_list backward(torch::autograd::AutogradContext* ctx,
                                               torch::autograd::tensor_list grad_out) {
    const Tensor grad = ctx->get_saved_variables()[0];
    return {grad * grad_out[0].unsqueeze(-1), Tensor(), Tensor(), Tensor()};
  }
};

}  // namespace

Tensor to_map_frame(const Tensor& traj, const Tensor& pose) {
  // traj (B, K, H, 2) agent frame -> (B, K*H, 2) map frame.
  const std::int64_t B = traj.size(0);
  const Tensor c = pose.select(1, 2).cos().view({B, 1, 1}), s = pose.select(1, 2).sin().view({B, 1, 1});
  const Tensor x = traj.select(-1, 0).reshape({B, -1, 1}), y = traj.select(-1, 1).reshape({B, -1, 1});
  const Tensor px = pose.select(1, 0).view({B, 1, 1}), py = pose.select(1, 1).view({B, 1, 1});
  return torch::cat({px + c * x - s * y, py + s * x + c * y}, 2);
}

Tensor offroad_surrogate(const Tensor& traj, const Tensor& pose, const std::vector<std::uint16_t>& map_id,
                         const std::vector<const feasibility::SignedDistanceField*>& sdfs, double margin) {
  const Tensor pts = to_map_frame(traj, pose);
  return OffroadHinge::apply(pts, &sdfs, &map_id, margin).mean(1);  // (B)
}

Tensor mtp_loss(const Tensor& traj, const Tensor& logits, const Tensor& gt, const Tensor& avail) {
  // Cui et al.: the mode closest to the truth (here by average displacement) is regressed
  // (smooth L1) and classified (cross-entropy); the other modes get no regression gradient.
  const Tensor d = ((traj - gt.unsqueeze(1)).pow(2).sum(-1) + 1e-9).sqrt();                     // (B, K, H)
  const Tensor ade = (d * avail.unsqueeze(1)).sum(-1) / avail.sum(-1, true).clamp_min(1.0);    // (B, K)
  const Tensor best = ade.argmin(1).detach();                                                   // (B)
  const std::int64_t B = traj.size(0), H = traj.size(2);
  const Tensor chosen = traj.gather(1, best.view({B, 1, 1, 1}).expand({B, 1, H, 2})).squeeze(1);  // (B, H, 2)
  const Tensor reg = (torch::smooth_l1_loss(chosen, gt, at::Reduction::None).sum(-1) * avail).sum(-1) /
                     avail.sum(-1).clamp_min(1.0);
  const Tensor cls = torch::nll_loss(torch::log_softmax(logits, 1), best, {}, at::Reduction::None);
  return reg + cls;  // (B)
}

Tensor mse_loss(const Tensor& traj, const Tensor& gt, const Tensor& avail) {
  // l5kit's baseline: the mean squared error over the available coordinates.
  const Tensor e = (traj.squeeze(1) - gt).pow(2).sum(-1) * avail;  // (B, H)
  return e.sum(-1) / (2.0 * avail.sum(-1).clamp_min(1.0));
}

LossTerms compute_loss(NetImpl& net, const Batch& b, const std::vector<const feasibility::SignedDistanceField*>& sdfs) {
  const ModelConfig& c = net.config();
  const NetOutput out = net.forward_train(b);
  LossTerms t;
  if (c.kind == ModelKind::Mtp) {
    t.nll = mtp_loss(out.traj, out.logits, b.future, b.future_avail).mean();
    t.total = t.nll;
  } else if (c.kind == ModelKind::RasterCnn) {
    t.nll = mse_loss(out.traj, b.future, b.future_avail).mean();
    t.total = t.nll;
  } else {
    // Eq. 9: L = L_c / s1^2 + L_o / s2^2 + log(s1 + 1) + log(s2 + 1), s = exp(log_sigma).
    t.nll = nll_loss(out.traj, out.logits, b.future, b.future_avail).mean();
    const Tensor s = net.log_sigma;
    t.total = t.nll * torch::exp(-2.0 * s[0]) + torch::log1p(torch::exp(s[0]));
    if (c.offroad_loss) {
      t.offroad = offroad_surrogate(out.traj, b.pose, b.map_id, sdfs, c.offroad_margin).mean();
      t.total = t.total + t.offroad * torch::exp(-2.0 * s[1]) + torch::log1p(torch::exp(s[1]));
    }
  }
  return t;
}

}  // namespace internal

// ---------------------------------------------------------------- the loop

namespace {

using internal::CheckpointFile;

// The epoch's order: a shuffle seeded by (seed, epoch), identical on every platform and after a
// resume.
std::vector<std::size_t> epoch_order(std::size_t n, std::uint64_t seed, int epoch) {
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  Rng rng(seed * 0x100000001B3ull + static_cast<std::uint64_t>(epoch) + 1);
  shuffle(order, rng);
  return order;
}

std::string num(double v) { return csv::number_text(v); }

std::string list(const std::vector<double>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + num(v[i]);
  return s;
}

std::vector<double> parse_list(const std::string& s) {
  std::vector<double> v;
  std::istringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) v.push_back(std::strtod(item.c_str(), nullptr));
  return v;
}

std::string record_text(const EpochRecord& r) {
  std::vector<double> ks(r.val.ks.begin(), r.val.ks.end());
  return "epoch=" + std::to_string(r.epoch) + " loss=" + num(r.train_loss) + " nll=" + num(r.train_nll) +
         " offroad=" + num(r.train_offroad) + " lr=" + num(r.learning_rate) + " sps=" + num(r.samples_per_s) +
         " seconds=" + num(r.seconds) + " val_samples=" + std::to_string(r.val.samples) + " val_nll=" +
         num(r.val.nll) + " val_exact=" + num(r.val.offroad_exact) + " val_count=" + num(r.val.offroad_count) +
         " ks=" + list(ks) + " ade=" + list(r.val.min_ade) + " fde=" + list(r.val.min_fde) +
         " rate=" + list(r.val.offroad_rate);
}

EpochRecord parse_record(const std::string& line) {
  std::map<std::string, std::string> kv;
  std::istringstream in(line);
  std::string tok;
  while (in >> tok) {
    const std::size_t eq = tok.find('=');
    if (eq != std::string::npos) kv[tok.substr(0, eq)] = tok.substr(eq + 1);
  }
  EpochRecord r;
  r.epoch = std::atoi(kv["epoch"].c_str());
  r.train_loss = std::strtod(kv["loss"].c_str(), nullptr);
  r.train_nll = std::strtod(kv["nll"].c_str(), nullptr);
  r.train_offroad = std::strtod(kv["offroad"].c_str(), nullptr);
  r.learning_rate = std::strtod(kv["lr"].c_str(), nullptr);
  r.samples_per_s = std::strtod(kv["sps"].c_str(), nullptr);
  r.seconds = std::strtod(kv["seconds"].c_str(), nullptr);
  r.val.samples = std::strtoull(kv["val_samples"].c_str(), nullptr, 10);
  r.val.nll = std::strtod(kv["val_nll"].c_str(), nullptr);
  r.val.offroad_exact = std::strtod(kv["val_exact"].c_str(), nullptr);
  r.val.offroad_count = std::strtod(kv["val_count"].c_str(), nullptr);
  for (double k : parse_list(kv["ks"])) r.val.ks.push_back(static_cast<std::size_t>(k));
  r.val.min_ade = parse_list(kv["ade"]);
  r.val.min_fde = parse_list(kv["fde"]);
  r.val.offroad_rate = parse_list(kv["rate"]);
  r.val.min_ade.resize(r.val.ks.size());
  r.val.min_fde.resize(r.val.ks.size());
  r.val.offroad_rate.resize(r.val.ks.size());
  return r;
}

struct RunState {
  int epochs_done = 0;
  std::int64_t step = 0;
  int best_epoch = 0;
  double best_score = std::numeric_limits<double>::infinity();
  double elapsed = 0.0;
  std::vector<EpochRecord> history;
};

std::string state_text(const RunState& s, std::uint64_t seed) {
  std::string out = "epochs_done=" + std::to_string(s.epochs_done) + "\nstep=" + std::to_string(s.step) +
                    "\nbest_epoch=" + std::to_string(s.best_epoch) + "\nbest_score=" + num(s.best_score) +
                    "\nelapsed=" + num(s.elapsed) + "\nseed=" + std::to_string(seed) + "\n";
  for (const EpochRecord& r : s.history) out += "record " + record_text(r) + "\n";
  return out;
}

RunState parse_state(const std::string& text, const std::string& name, std::uint64_t* seed) {
  RunState s;
  std::istringstream in(text);
  std::string line;
  bool any = false;
  while (std::getline(in, line)) {
    if (line.rfind("record ", 0) == 0) {
      s.history.push_back(parse_record(line.substr(7)));
      continue;
    }
    const std::size_t eq = line.find('=');
    if (eq == std::string::npos) continue;
    const std::string k = line.substr(0, eq), v = line.substr(eq + 1);
    any = true;
    if (k == "epochs_done") s.epochs_done = std::atoi(v.c_str());
    else if (k == "step") s.step = std::atoll(v.c_str());
    else if (k == "best_epoch") s.best_epoch = std::atoi(v.c_str());
    else if (k == "best_score") s.best_score = std::strtod(v.c_str(), nullptr);
    else if (k == "elapsed") s.elapsed = std::strtod(v.c_str(), nullptr);
    else if (k == "seed" && seed) *seed = std::strtoull(v.c_str(), nullptr, 10);
  }
  if (!any) throw PredictorError(name + ": not a resume file (no training state; use the .resume file)");
  return s;
}

std::string info_json(const TrainData& data, const RunState& s, const ModelConfig& c, std::size_t parameters,
                      const Metrics& best) {
  std::string d;
  for (char ch : data.description) {
    if (ch == '"' || ch == '\\') d += '\\';
    d += ch;
  }
  return "{\"data\":\"" + d + "\",\"train_samples\":" + std::to_string(data.train.count) +
         ",\"val_samples\":" + std::to_string(data.val.count) + ",\"best_epoch\":" + std::to_string(s.best_epoch) +
         ",\"epochs\":" + std::to_string(s.epochs_done) + ",\"parameters\":" + std::to_string(parameters) +
         ",\"seconds\":" + num(s.elapsed) + ",\"config\":" + to_json(c) + ",\"val\":" + best.json() + "}";
}

double learning_rate(double base, std::int64_t step, std::int64_t warmup_steps) {
  // Linear warm-up to `base` over the warm-up epochs, then inverse-square-root decay (the
  // Transformer's schedule): independent of the run's length, so stopping and resuming keep it.
  const double s = static_cast<double>(step + 1);
  if (warmup_steps <= 0) return base;
  const double w = static_cast<double>(warmup_steps);
  return base * std::min(s / w, std::sqrt(w / s));
}

}  // namespace

std::string TrainReport::json() const {
  return "{\"epochs_run\":" + std::to_string(epochs_run) + ",\"last_epoch\":" + std::to_string(last_epoch) +
         ",\"best_epoch\":" + std::to_string(best_epoch) + ",\"interrupted\":" + (interrupted ? "true" : "false") +
         ",\"resumed\":" + (resumed ? "true" : "false") + ",\"seconds\":" + num(seconds) +
         ",\"parameters\":" + std::to_string(parameters) + ",\"best\":" + best.json() + "}";
}

TrainReport train(const TrainData& data, const TrainOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const auto now_s = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  ModelConfig config = options.model;
  std::uint64_t seed = options.seed;
  RunState state;
  CheckpointFile resume_file;
  const std::string resume_path = options.out + ".resume";
  if (options.resume) {
    resume_file = internal::read_checkpoint(resume_path);
    config = config_from_text(resume_file.config, resume_path);
    state = parse_state(resume_file.state, resume_path, &seed);
  }
  validate(config);
  if (config.kind == ModelKind::ConstantVelocity) throw PredictorError("the constant-velocity baseline has nothing to train");
  const int batch = options.batch > 0 ? options.batch : config.batch;
  const double base_lr = options.learning_rate > 0.0 ? options.learning_rate : config.learning_rate;
  const int warmup = options.warmup_epochs >= 0 ? options.warmup_epochs : config.warmup_epochs;
  if (batch < 2) throw PredictorError("training needs a batch of at least 2 (batch normalisation)");
  const FeatureSpec want = FeatureSpec::of(config, true);
  for (const Features* f : {&data.train, &data.val}) {
    if (f->spec.history != want.history || f->spec.future != want.future || f->spec.raster_size != want.raster_size)
      throw PredictorError("training data: features (history " + std::to_string(f->spec.history) + ", future " +
                           std::to_string(f->spec.future) + ", raster " + std::to_string(f->spec.raster_size) +
                           ") do not fit the model (history " + std::to_string(want.history) + ", future " +
                           std::to_string(want.future) + ", raster " + std::to_string(want.raster_size) + ")");
  }
  if (data.train.count < 2) throw PredictorError("training data: fewer than 2 training samples");
  std::vector<const feasibility::SignedDistanceField*> sdfs;
  std::vector<const map::GridIndex*> indexes;
  for (const TrainMap& m : data.maps) {
    sdfs.push_back(m.sdf);
    indexes.push_back(m.index);
  }
  if (config.offroad_loss)
    for (std::uint16_t id : data.train.map_id)
      if (id >= sdfs.size() || !sdfs[id]) throw PredictorError("training data: the off-road loss needs an SDF for every map");

  torch::manual_seed(seed);
  std::shared_ptr<internal::NetImpl> net = internal::make_net(config);
  torch::optim::Adam optimizer(net->parameters(), torch::optim::AdamOptions(base_lr));
  TrainReport report;
  report.parameters = net->parameter_count();
  if (!options.init.empty() && !options.resume) {
    const CheckpointFile init = internal::read_checkpoint(options.init);
    const ModelConfig from = config_from_text(init.config, options.init);
    if (from.kind != config.kind)
      throw PredictorError(options.init + ": a " + std::string(kind_name(from.kind)) + " model cannot initialise a " +
                           kind_name(config.kind) + " model");
    internal::load_module(*net, init.weights, options.init);
  }
  if (options.resume) {
    internal::load_module(*net, resume_file.weights, resume_path);
    try {
      torch::serialize::InputArchive archive;
      std::istringstream in(resume_file.optimizer);
      archive.load_from(in);
      optimizer.load(archive);
    } catch (const c10::Error& e) {
      throw PredictorError(resume_path + ": cannot restore the optimiser: " + e.what_without_backtrace());
    }
    report.resumed = true;
  }
  for (const EpochRecord& r : state.history)
    if (r.epoch == state.best_epoch) report.best = r.val;

  const std::size_t n = data.train.count;
  const std::size_t full = n / static_cast<std::size_t>(batch);
  const std::size_t steps_per_epoch = full + ((n % batch) >= 2 ? 1 : 0);  // a last batch of 1 is dropped
  const std::int64_t warmup_steps = static_cast<std::int64_t>(warmup) * static_cast<std::int64_t>(steps_per_epoch);
  std::vector<std::size_t> val_rows;
  const std::size_t val_n = options.val_limit ? std::min(options.val_limit, data.val.count) : data.val.count;
  for (std::size_t i = 0; i < val_n; ++i) val_rows.push_back(i * data.val.count / val_n);
  // A strided subset, fixed for the run.
  const Features val_subset = val_n < data.val.count ? data.val.subset(val_rows) : Features{data.val.spec};
  const Features& val = val_n < data.val.count ? val_subset : data.val;

  // Data parallelism: R copies on one intra-op thread each while training; validation gets the
  // threads back.
  const int threads = torch::get_num_threads();
  const int copies = options.replicas > 0 ? options.replicas : threads;
  internal::Replicas replicas(net, copies);
  const auto training_threads = [&](bool on) { torch::set_num_threads(on && copies > 1 ? 1 : threads); };
  internal::BatchBuilder val_builder;
  const double run_start = state.elapsed;
  std::size_t run_samples = 0;
  const int first_epoch = state.epochs_done;
  const std::size_t K = static_cast<std::size_t>(config.hypotheses());
  std::vector<float> xy, conf;
  for (int epoch = first_epoch; epoch < options.epochs; ++epoch) {
    torch::manual_seed(seed * 1000003ull + static_cast<std::uint64_t>(epoch));
    const std::vector<std::size_t> order = epoch_order(n, seed, epoch);
    replicas.train(true);
    training_threads(true);
    const double epoch_start = now_s();
    double sum_loss = 0.0, sum_nll = 0.0, sum_off = 0.0, lr = base_lr;
    std::size_t done = 0;
    bool stop = false;
    for (std::size_t s = 0; s < steps_per_epoch; ++s) {
      if (options.interrupted && options.interrupted()) {
        stop = true;
        break;
      }
      const std::size_t begin = s * static_cast<std::size_t>(batch);
      const std::size_t m = std::min<std::size_t>(static_cast<std::size_t>(batch), n - begin);
      lr = learning_rate(base_lr, state.step, warmup_steps);
      for (auto& group : optimizer.param_groups()) static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr);
      optimizer.zero_grad();
      const internal::StepLoss t = replicas.forward_backward(data.train, order.data() + begin, m, sdfs,
                                                             seed * 1000003ull + static_cast<std::uint64_t>(state.step));
      if (options.clip_norm > 0.0) torch::nn::utils::clip_grad_norm_(net->parameters(), options.clip_norm);
      optimizer.step();
      replicas.sync();
      ++state.step;
      const double w = static_cast<double>(m);
      sum_loss += t.total * w;
      sum_nll += t.nll * w;
      sum_off += t.offroad * w;
      done += m;
      run_samples += m;
      if (options.progress) {
        TrainProgress p;
        p.epoch = epoch + 1;
        p.epochs = options.epochs;
        p.done = done;
        p.total = n;
        p.loss = sum_loss / static_cast<double>(done);
        p.nll = sum_nll / static_cast<double>(done);
        p.offroad = sum_off / static_cast<double>(done);
        const double el = now_s();
        p.samples_per_s = static_cast<double>(run_samples) / std::max(1e-9, el);
        const double left = static_cast<double>(options.epochs - epoch - 1) * static_cast<double>(n) +
                            static_cast<double>(n - done);
        p.eta_s = left / std::max(1e-9, p.samples_per_s);
        options.progress(p);
      }
    }
    training_threads(false);
    if (stop) {
      report.interrupted = true;
      break;
    }
    // Validation: the model decodes autoregressively, as at inference.
    EpochRecord rec;
    rec.epoch = epoch + 1;
    rec.train_loss = sum_loss / static_cast<double>(std::max<std::size_t>(done, 1));
    rec.train_nll = sum_nll / static_cast<double>(std::max<std::size_t>(done, 1));
    rec.train_offroad = sum_off / static_cast<double>(std::max<std::size_t>(done, 1));
    rec.learning_rate = lr;
    rec.seconds = now_s() - epoch_start;
    rec.samples_per_s = static_cast<double>(done) / std::max(1e-9, rec.seconds);
    if (val.count) {
      internal::run_network(*net, val_builder, val, 256, xy, conf);
      const std::vector<AgentForecast> fc =
          internal::forecasts_from(val, xy, conf, K, static_cast<std::size_t>(config.future));
      std::vector<std::size_t> ks;
      for (std::size_t k : {std::size_t{1}, std::size_t{3}, std::size_t{6}})
        if (k <= K && std::find(ks.begin(), ks.end(), k) == ks.end()) ks.push_back(k);
      if (std::find(ks.begin(), ks.end(), K) == ks.end()) ks.push_back(K);
      rec.val = evaluate(fc, val, indexes, ks);
    }
    state.history.push_back(rec);
    state.epochs_done = epoch + 1;
    state.elapsed = run_start + now_s();
    // The best model: the lowest validation minADE over all K hypotheses (the training loss when
    // there is no validation set).
    const double score = val.count ? rec.val.ade(K) : rec.train_loss;
    const bool improved = std::isfinite(score) && score < state.best_score;
    if (improved) {
      state.best_score = score;
      state.best_epoch = epoch + 1;
      report.best = rec.val;
      CheckpointFile best;
      best.config = to_text(config);
      best.info = info_json(data, state, config, report.parameters, rec.val);
      best.weights = internal::save_module(*net);
      internal::write_checkpoint(options.out, best);
    }
    CheckpointFile last;
    last.config = to_text(config);
    last.info = info_json(data, state, config, report.parameters, report.best);
    last.state = state_text(state, seed);
    last.weights = internal::save_module(*net);
    {
      torch::serialize::OutputArchive archive;
      optimizer.save(archive);
      std::ostringstream out;
      archive.save_to(out);
      last.optimizer = out.str();
    }
    internal::write_checkpoint(resume_path, last);
    if (!options.curves_png.empty()) write_training_curves(state.history, options.curves_png);
    ++report.epochs_run;
    if (options.progress) {
      TrainProgress p;
      p.epoch = epoch + 1;
      p.epochs = options.epochs;
      p.done = p.total = n;
      p.loss = rec.train_loss;
      p.nll = rec.train_nll;
      p.offroad = rec.train_offroad;
      p.samples_per_s = rec.samples_per_s;
      p.epoch_end = true;
      p.val = rec.val;
      p.improved = improved;
      options.progress(p);
    }
    if (options.max_minutes > 0.0 && now_s() > options.max_minutes * 60.0) break;
  }
  report.last_epoch = state.epochs_done;
  report.best_epoch = state.best_epoch;
  report.history = state.history;
  report.seconds = now_s();
  return report;
}

}  // namespace catf::predictor
