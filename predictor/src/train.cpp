// Training (libtorch): the epoch loop, its records and the learning-rate schedule; the losses are
// in losses.cpp, the model files in checkpoint.cpp, the resume state's text in resume_state.cpp.
#include "catf/predictor/train.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "catf/common/csv.h"
#include "catf/common/json.h"
#include "catf/common/random.h"
#include "checkpoint.h"
#include "distributed.h"
#include "forecast.h"
#include "losses.h"
#include "nn/batch_builder.h"
#include "nn/module_io.h"
#include "nn/net.h"
#include "nn/run.h"
#include "replicas.h"
#include "resume_state.h"

namespace catf::predictor {

// ---------------------------------------------------------------- the loop

namespace {

using internal::CheckpointFile;
using internal::RunState;

// The epoch's order: a shuffle seeded by (seed, epoch), identical on every platform and after a
// resume.
std::vector<std::size_t> epoch_order(std::size_t n, std::uint64_t seed, int epoch) {
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  Rng rng(seed * 0x100000001B3ull + static_cast<std::uint64_t>(epoch) + 1);
  shuffle(order, rng);
  return order;
}

// Samples per epoch: a weighted file's samples count as often as its weight.
std::size_t epoch_visits(const TrainData& d) { return d.train_visits.empty() ? d.train.count : d.train_visits.size(); }

// The model file's information: what was trained on, for how long, the configuration and the
// best validation metrics.
std::string info_json(const TrainData& data, const RunState& s, const ModelConfig& c, std::size_t parameters,
                      const Metrics& best) {
  json::Writer out;
  out.begin_object().field("data", data.description).field("train_samples", epoch_visits(data));
  out.field("val_samples", data.val.count).field("best_epoch", s.best_epoch).field("epochs", s.epochs_done);
  out.field("parameters", parameters).field("seconds", s.elapsed).key("config");
  to_json(out, c);
  out.key("val");
  best.json(out);
  return out.end_object().take();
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

void TrainReport::json(catf::json::Writer& out) const {
  out.begin_object().field("epochs_run", epochs_run).field("last_epoch", last_epoch).field("best_epoch", best_epoch);
  out.field("interrupted", interrupted).field("resumed", resumed).field("seconds", seconds).field("steps", steps);
  out.field("train_samples", train_samples).field("train_seconds", train_seconds);
  out.field("allreduce_seconds", allreduce_seconds).field("allreduce_buckets", allreduce_buckets);
  out.field("allreduce_overlapped", allreduce_overlapped).field("parameters", parameters).key("best");
  best.json(out);
  out.end_object();
}

std::string TrainReport::json() const {
  catf::json::Writer out;
  json(out);
  return out.take();
}

namespace {

// Summed over the ranks with each step's gradients: the loss, its NLL and off-road terms, and the
// stop flag.
constexpr std::size_t kStepScalars = 4;

// One training run: the network, its optimiser and copies, the run's state, and the steps of
// the loop (an epoch of training, its validation, the checkpoints, the progress reports).
class Run {
 public:
  Run(const TrainData& data, const TrainOptions& options) : data_(data), options_(options) {}

  TrainReport go() {
    start();
    const int first_epoch = state_.epochs_done;
    for (int epoch = first_epoch; epoch < options_.epochs && !steps_done(); ++epoch) {
      EpochRecord rec = train_epoch(epoch);
      if (report_.interrupted) break;
      if (val_->count && leader()) rec.val = validation_metrics();
      finish_epoch(rec);
      // Rank 0's clock decides for every rank.
      const bool late = leader() && options_.max_minutes > 0.0 && seconds() > options_.max_minutes * 60.0;
      if (group_ ? group_->any(late) : late) break;
    }
    // A run whose every score was NaN or infinite kept no model: say so, rather than name a file
    // it never wrote (or an older one at that name).
    if (leader() && report_.epochs_run > 0 && state_.best_epoch == 0)
      throw PredictorError(options_.out + ": not written: no epoch reached a finite " +
                           (val_->count ? "validation minADE" : "training loss") +
                           " (training diverged; a lower --lr may help)");
    report_.last_epoch = state_.epochs_done;
    report_.best_epoch = state_.best_epoch;
    report_.history = state_.history;
    report_.seconds = seconds();
    if (reducer_ && reducer_->sent_total() > 0)
      report_.allreduce_overlapped = static_cast<double>(reducer_->sent_early()) / static_cast<double>(reducer_->sent_total());
    return std::move(report_);
  }

 private:
  bool leader() const { return !group_ || group_->rank() == 0; }
  bool steps_done() const { return options_.max_steps > 0 && state_.step >= options_.max_steps; }

  double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }
  std::uint64_t step_seed(std::uint64_t k) const { return seed_ * 1000003ull + k; }

  // The configuration and state (fresh, or from OUT.resume), the checks of the data, the
  // network (initialised, fine-tuned from --init or resumed) and the validation subset.
  void start() {
    config_ = options_.model;
    seed_ = options_.seed;
    if (options_.distributed.world_size > 1) group_ = std::make_unique<internal::Group>(options_.distributed);
    CheckpointFile resume;
    if (options_.resume) {
      resume = read_resume();
      config_ = config_from_text(resume.config, resume_path());
      state_ = internal::parse_state(resume.state, resume_path(), &seed_);
    }
    predictor::validate(config_);
    if (config_.kind == ModelKind::ConstantVelocity) throw PredictorError("the constant-velocity baseline has nothing to train");
    if (config_.ensemble > 1)
      throw PredictorError("an ensemble is not trained as one: train its members (other seeds), then join them with catf ensemble");
    batch_ = options_.batch > 0 ? options_.batch : config_.batch;
    base_lr_ = options_.learning_rate > 0.0 ? options_.learning_rate : config_.learning_rate;
    int warmup = options_.warmup_epochs >= 0 ? options_.warmup_epochs : config_.warmup_epochs;
    if (options_.resume) keep_schedule(warmup);
    state_.batch = batch_, state_.learning_rate = base_lr_, state_.warmup_epochs = warmup;
    if (batch_ < 2) throw PredictorError("training needs a batch of at least 2 (batch normalisation)");
    check_data();
    torch::manual_seed(seed_);
    net_ = internal::make_net(config_);
    optimizer_ = std::make_unique<torch::optim::Adam>(net_->parameters(), torch::optim::AdamOptions(base_lr_));
    report_.parameters = net_->parameter_count();
    if (!options_.init.empty() && !options_.resume && leader()) initialise_from(options_.init);
    if (options_.resume) restore(resume);
    if (group_) take_rank0_weights();
    for (const EpochRecord& r : state_.history)
      if (r.epoch == state_.best_epoch) report_.best = r.val;
    const std::size_t n = epoch_visits(data_);
    steps_per_epoch_ = n / static_cast<std::size_t>(batch_) + ((n % batch_) >= 2 ? 1 : 0);  // a last batch of 1 is dropped
    warmup_steps_ = static_cast<std::int64_t>(warmup) * static_cast<std::int64_t>(steps_per_epoch_);
    choose_validation();
    // Data parallelism: R copies on one intra-op thread each while training; validation gets
    // the threads back.
    threads_ = torch::get_num_threads();
    copies_ = options_.replicas > 0 ? options_.replicas : threads_;
    replicas_ = std::make_unique<internal::Replicas>(net_, copies_);
    if (group_ && group_->share("copies", std::to_string(copies_)) != std::to_string(copies_))
      throw PredictorError("distributed training: rank " + std::to_string(group_->rank()) + " runs " +
                           std::to_string(copies_) + " copies, rank 0 another number (give every rank the same --threads)");
    if (group_)
      reducer_ = std::make_unique<internal::GradientReducer>(
          *group_, net_->parameters(), static_cast<std::size_t>(options_.distributed.bucket_mb * 1024.0 * 1024.0),
          kStepScalars);
    if (reducer_) report_.allreduce_buckets = static_cast<int>(reducer_->buckets());
    run_start_ = state_.elapsed;
  }

  // A resumed run continues the interrupted run's schedule: its batch, learning rate and
  // warm-up (once, a resume without --warmup-epochs took the preset's 5 instead of the run's 1,
  // and the learning rate jumped 2.2x). Asking for another is an error: --init fine-tunes.
  void keep_schedule(int& warmup) {
    auto keep = [&](bool given, bool differs, const std::string& what) {
      if (given && differs)
        throw PredictorError(resume_path() + ": " + what + " differs from the interrupted run's; a resumed run keeps its " +
                             "schedule (start a new run with --init to fine-tune with another)");
    };
    if (state_.batch > 0) {
      keep(options_.batch > 0, options_.batch != state_.batch, "--batch " + std::to_string(options_.batch));
      batch_ = state_.batch;
    }
    if (state_.learning_rate > 0.0) {
      keep(options_.learning_rate > 0.0, options_.learning_rate != state_.learning_rate, "--lr " + csv::number_text(options_.learning_rate));
      base_lr_ = state_.learning_rate;
    }
    if (state_.warmup_epochs >= 0) {
      keep(options_.warmup_epochs >= 0, options_.warmup_epochs != state_.warmup_epochs,
           "--warmup-epochs " + std::to_string(options_.warmup_epochs));
      warmup = state_.warmup_epochs;
    }
  }

  // Every rank starts from rank 0's weights and buffers. Of the buffers, training changes only
  // batch normalisation's statistics; they are never synchronised again: only rank 0 validates
  // and writes files, with its own, as one process keeps its first copy's (and a training
  // forward does not read them).
  void take_rank0_weights() {
    std::vector<torch::Tensor> weights = net_->parameters();
    for (const torch::Tensor& b : net_->buffers()) weights.push_back(b);
    group_->broadcast(weights);
  }

  // OUT.resume: rank 0 reads it and hands its bytes to the others.
  CheckpointFile read_resume() {
    if (!group_) return internal::read_checkpoint(resume_path());
    std::string bytes, error;
    CheckpointFile file;
    if (leader()) {
      try {
        bytes = internal::read_checkpoint_bytes(resume_path());
        file = internal::decode_checkpoint(bytes, resume_path());
      } catch (const PredictorError& e) {
        error = e.what();
      }
    }
    const std::string failed = group_->share("resume_error", error);
    if (!failed.empty()) throw PredictorError(leader() ? failed : "rank 0: " + failed);
    bytes = group_->share("resume", bytes);
    return leader() ? file : internal::decode_checkpoint(bytes, resume_path() + " (from rank 0)");
  }

  std::string resume_path() const { return options_.out + ".resume"; }

  void check_data() {
    const FeatureSpec want = FeatureSpec::of(config_, true);
    for (const Features* f : {&data_.train, &data_.val}) {
      if (!f->spec.same_layout(want))
        throw PredictorError("training data: features (history " + std::to_string(f->spec.history) + ", future " +
                             std::to_string(f->spec.future) + ", raster " + std::to_string(f->spec.raster_size) +
                             ") do not fit the model (history " + std::to_string(want.history) + ", future " +
                             std::to_string(want.future) + ", raster " + std::to_string(want.raster_size) +
                             (want.unknown_outside_map ? ", unmapped colour" : "") + ")");
    }
    if (data_.train.count < 2) throw PredictorError("training data: fewer than 2 training samples");
    for (std::size_t v : data_.train_visits)
      if (v >= data_.train.count)
        throw PredictorError("training data: a visit names sample " + std::to_string(v) + " of " +
                             std::to_string(data_.train.count));
    for (const TrainMap& m : data_.maps) {
      sdfs_.push_back(m.sdf);
      indexes_.push_back(m.index);
    }
    if (config_.offroad_loss)
      for (std::uint16_t id : data_.train.map_id)
        if (id >= sdfs_.size() || !sdfs_[id]) throw PredictorError("training data: the off-road loss needs an SDF for every map");
  }

  void initialise_from(const std::string& path) {
    const CheckpointFile init = internal::read_checkpoint(path);
    const ModelConfig from = config_from_text(init.config, path);
    if (from.kind != config_.kind)
      throw PredictorError(path + ": a " + std::string(kind_name(from.kind)) + " model cannot initialise a " +
                           kind_name(config_.kind) + " model");
    internal::load_module(*net_, init.weights, path);
  }

  void restore(const CheckpointFile& resume) {
    internal::load_module(*net_, resume.weights, resume_path());
    internal::load_optimizer(*optimizer_, resume.optimizer, resume_path());
    check_optimizer_state();
    report_.resumed = true;
  }

  // Adam's moments as read must match the parameters they belong to (libtorch takes them as
  // they are, and a mismatch would fail inside the first step).
  void check_optimizer_state() const {
    std::size_t k = 0;
    for (const auto& group : optimizer_->param_groups())
      for (const torch::Tensor& p : group.params()) {
        ++k;
        const auto it = optimizer_->state().find(c10::guts::to_string(p.unsafeGetTensorImpl()));
        if (it == optimizer_->state().end()) continue;  // not stepped yet
        const auto& state = static_cast<const torch::optim::AdamParamState&>(*it->second);
        for (const torch::Tensor& m : {state.exp_avg(), state.exp_avg_sq()})
          if (!m.defined() || m.sizes() != p.sizes() || m.dtype() != p.dtype() || !m.is_contiguous() ||
              !torch::isfinite(m).all().item<bool>())
            throw PredictorError(resume_path() + ": cannot restore the optimiser: its state for parameter " +
                                 std::to_string(k) + " does not fit the model");
      }
  }

  // A strided subset of --val-limit samples, fixed for the run.
  void choose_validation() {
    const Features& all = data_.val;
    const std::size_t n = options_.val_limit ? std::min(options_.val_limit, all.count) : all.count;
    if (n == all.count) {
      val_ = &all;
      return;
    }
    std::vector<std::size_t> rows;
    for (std::size_t i = 0; i < n; ++i) rows.push_back(i * all.count / n);
    val_subset_ = all.subset(rows);
    val_ = &val_subset_;
  }

  void set_training_threads(bool on) { torch::set_num_threads(on && copies_ > 1 ? 1 : threads_); }

  // One epoch over the training samples in the epoch's seeded order; sets report_.interrupted
  // when options.interrupted() asks to stop (the epoch is then not counted).
  EpochRecord train_epoch(int epoch) {
    torch::manual_seed(step_seed(static_cast<std::uint64_t>(epoch)));
    const std::size_t n = epoch_visits(data_);
    std::vector<std::size_t> order = epoch_order(n, seed_, epoch);
    if (!data_.train_visits.empty())
      for (std::size_t& o : order) o = data_.train_visits[o];
    replicas_->train(true);
    set_training_threads(true);
    const double epoch_start = seconds();
    Sums sums;
    double lr = base_lr_;
    for (std::size_t s = 0; s < steps_per_epoch_; ++s) {
      // Distributed, a stop travels with the step's gradients, so that every rank stops there.
      const bool stop = options_.interrupted && options_.interrupted();
      if (stop && !group_) {
        report_.interrupted = true;
        break;
      }
      if (steps_done()) break;
      const std::size_t begin = s * static_cast<std::size_t>(batch_);
      const std::size_t m = std::min<std::size_t>(static_cast<std::size_t>(batch_), n - begin);
      lr = learning_rate(base_lr_, state_.step, warmup_steps_);
      if (!step(order.data() + begin, m, lr, stop, sums)) {
        report_.interrupted = true;
        break;
      }
      if (options_.progress && leader()) options_.progress(running(epoch, sums));
    }
    set_training_threads(false);
    EpochRecord rec;
    rec.epoch = epoch + 1;
    rec.train_loss = sums.mean(sums.loss);
    rec.train_nll = sums.mean(sums.nll);
    rec.train_offroad = sums.mean(sums.offroad);
    rec.learning_rate = lr;
    rec.seconds = seconds() - epoch_start;
    report_.train_seconds += rec.seconds;
    rec.samples_per_s = static_cast<double>(sums.done) / std::max(1e-9, rec.seconds);
    return rec;
  }

  struct Sums {
    double loss = 0.0, nll = 0.0, offroad = 0.0;
    std::size_t done = 0;
    double mean(double sum) const { return sum / static_cast<double>(std::max<std::size_t>(done, 1)); }
  };

  // One optimiser step; false (and no update) when a rank asked to stop.
  bool step(const std::size_t* rows, std::size_t m, double lr, bool stop, Sums& sums) {
    for (auto& group : optimizer_->param_groups()) static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr);
    optimizer_->zero_grad();
    // One copy: its gradients are final as the backward pass makes them, so buckets go out then.
    if (reducer_) reducer_->arm(copies_ == 1 && options_.distributed.bucket_mb > 0.0);
    const std::size_t first = group_ ? static_cast<std::size_t>(group_->rank() * copies_) : 0;
    const std::size_t shares = static_cast<std::size_t>((group_ ? group_->world() : 1) * copies_);
    internal::StepLoss t = replicas_->forward_backward(data_.train, rows, m, sdfs_,
                                                       step_seed(static_cast<std::uint64_t>(state_.step)), first, shares);
    if (group_) {
      std::vector<double> terms = {t.total, t.nll, t.offroad, stop ? 1.0 : 0.0};  // kStepScalars
      const double reduce_start = seconds();
      reducer_->finish(terms);
      report_.allreduce_seconds += seconds() - reduce_start;
      if (terms[3] > 0.0) return false;
      t = {terms[0], terms[1], terms[2]};
    }
    if (options_.clip_norm > 0.0) torch::nn::utils::clip_grad_norm_(net_->parameters(), options_.clip_norm);
    optimizer_->step();
    replicas_->sync();
    ++state_.step;
    ++report_.steps;
    report_.train_samples += m;
    const double w = static_cast<double>(m);
    sums.loss += t.total * w;
    sums.nll += t.nll * w;
    sums.offroad += t.offroad * w;
    sums.done += m;
    run_samples_ += m;
    return true;
  }

  TrainProgress running(int epoch, const Sums& sums) const {
    TrainProgress p;
    p.epoch = epoch + 1;
    p.epochs = options_.epochs;
    p.done = sums.done;
    p.total = epoch_visits(data_);
    p.loss = sums.mean(sums.loss);
    p.nll = sums.mean(sums.nll);
    p.offroad = sums.mean(sums.offroad);
    p.samples_per_s = static_cast<double>(run_samples_) / std::max(1e-9, seconds());
    const double n = static_cast<double>(epoch_visits(data_));
    const double left = static_cast<double>(options_.epochs - epoch - 1) * n + (n - static_cast<double>(sums.done));
    p.eta_s = left / std::max(1e-9, p.samples_per_s);
    return p;
  }

  // The validation subset decoded as at inference, its metrics at K = 1, 3, 6 and all hypotheses.
  Metrics validation_metrics() {
    const std::size_t K = static_cast<std::size_t>(config_.hypotheses());
    val_builders_.resize(static_cast<std::size_t>(std::max(1, torch::get_num_threads())));
    internal::run_network(*net_, val_builders_, *val_, 256, xy_, conf_);
    if (config_.mode_selection == "coverage") calibrate_ranks(K);
    const std::vector<AgentForecast> fc = internal::forecasts_from(*val_, xy_, conf_, K, static_cast<std::size_t>(config_.future));
    std::vector<std::size_t> ks;
    for (std::size_t k : {std::size_t{1}, std::size_t{3}, std::size_t{6}, K})
      if (k <= K && std::find(ks.begin(), ks.end(), k) == ks.end()) ks.push_back(k);
    EvaluateOptions options;
    options.ks = ks;
    options.by_agent = false;  // every epoch: the paper's metrics only
    return evaluate(fc, *val_, indexes_, options).metrics;
  }

  // Coverage-ranked outputs: their rank confidences measured on this validation, for the model
  // saved after it and for these metrics.
  void calibrate_ranks(std::size_t K) {
    config_.rank_confidences = internal::rank_confidences(*val_, xy_, K, static_cast<std::size_t>(config_.future));
    net_->set_rank_confidences(config_.rank_confidences);
    for (std::size_t i = 0; i < conf_.size(); ++i) conf_[i] = static_cast<float>(config_.rank_confidences[i % K]);
  }

  // Records the epoch, keeps the best model (the lowest validation minADE over all K hypotheses;
  // the training loss without a validation set), writes OUT.resume and the curves, reports.
  void finish_epoch(const EpochRecord& rec) {
    state_.history.push_back(rec);
    state_.epochs_done = rec.epoch;
    state_.elapsed = run_start_ + seconds();
    const double score = val_->count ? rec.val.ade(static_cast<std::size_t>(config_.hypotheses())) : rec.train_loss;
    const bool improved = std::isfinite(score) && score < state_.best_score;
    ++report_.epochs_run;
    if (!leader()) return;  // rank 0 keeps the files
    if (improved) {
      state_.best_score = score;
      state_.best_epoch = rec.epoch;
      report_.best = rec.val;
      internal::write_checkpoint(options_.out, checkpoint(rec.val, false));
    }
    internal::write_checkpoint(resume_path(), checkpoint(report_.best, true));
    if (!options_.curves_png.empty()) write_training_curves(state_.history, options_.curves_png);
    if (options_.progress) {
      TrainProgress p;
      p.epoch = rec.epoch;
      p.epochs = options_.epochs;
      p.done = p.total = epoch_visits(data_);
      p.loss = rec.train_loss;
      p.nll = rec.train_nll;
      p.offroad = rec.train_offroad;
      p.samples_per_s = rec.samples_per_s;
      p.epoch_end = true;
      p.val = rec.val;
      p.improved = improved;
      options_.progress(p);
    }
  }

  // The model as it is now; with `resumable`, the run's state and the optimiser's too.
  CheckpointFile checkpoint(const Metrics& best, bool resumable) const {
    CheckpointFile f;
    f.config = to_text(config_);
    f.info = info_json(data_, state_, config_, report_.parameters, best);
    f.weights = internal::save_module(*net_);
    if (resumable) {
      f.state = internal::state_json(state_, seed_);
      f.optimizer = internal::save_optimizer(*optimizer_);
    }
    return f;
  }

  const TrainData& data_;
  const TrainOptions& options_;
  const std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  ModelConfig config_;
  std::uint64_t seed_ = 0;
  RunState state_;
  TrainReport report_;
  int batch_ = 0;
  double base_lr_ = 0.0;
  std::size_t steps_per_epoch_ = 0;
  std::int64_t warmup_steps_ = 0;
  std::vector<const feasibility::SignedDistanceField*> sdfs_;
  std::vector<const map::GridIndex*> indexes_;
  std::shared_ptr<internal::NetImpl> net_;
  std::unique_ptr<torch::optim::Adam> optimizer_;
  std::unique_ptr<internal::Replicas> replicas_;
  std::unique_ptr<internal::Group> group_;  // distributed: this rank's group
  std::unique_ptr<internal::GradientReducer> reducer_;  // distributed: the gradients' all-reduce
  int threads_ = 1, copies_ = 1;
  Features val_subset_;
  const Features* val_ = nullptr;
  std::vector<internal::BatchBuilder> val_builders_;
  std::vector<float> xy_, conf_;
  double run_start_ = 0.0;
  std::size_t run_samples_ = 0;
};

}  // namespace

TrainReport train(const TrainData& data, const TrainOptions& options) { return Run(data, options).go(); }

}  // namespace catf::predictor
