// catf train: trains CATF, CATF_l or a baseline on a synthetic town (the default) or on a map and
// its tracks, with a progress bar, validation each epoch, the best model kept and --resume.

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <csignal>
#include <cstdio>
#include <map>
#include <memory>
#include <sstream>

#include "catf/common/csv.h"
#include "catf/predictor/data.h"
#include "catf/predictor/predictor.h"
#include "catf/predictor/train.h"
#include "commands.h"
#include "data_flags.h"
#include "map_source.h"

namespace catf::cli {
namespace {

volatile std::sig_atomic_t g_interrupted = 0;
void on_signal(int) { g_interrupted = 1; }

std::string duration(double s) {
  if (!(s >= 0.0) || s > 1e7) return "--:--";
  const long t = static_cast<long>(s + 0.5);
  char buf[32];
  if (t >= 3600) std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, t / 60 % 60, t % 60);
  else std::snprintf(buf, sizeof buf, "%ld:%02ld", t / 60, t % 60);
  return buf;
}

// catf train's flags, beside the map and data flags.
Args parse_train_flags(const std::vector<std::string>& argv) {
  std::set<std::string> valued = kMapFlags;
  valued.insert(kDataFlags.begin(), kDataFlags.end());
  for (const char* f : {"--kind", "--preset", "--epochs", "--batch", "--lr", "--warmup-epochs", "--seed", "--threads",
                        "--history", "--future", "--max-samples", "--val-limit", "--max-minutes", "--out",
                        "--curves", "--decoder-passes", "--decoder-chunk", "--activation", "--offroad-margin", "--init",
                        "--replicas", "--decoder", "--backbone", "--dropout", "--max-steps", "--world-size", "--rank",
                        "--master", "--dist-timeout", "--bucket-mb"})
    valued.insert(f);
  std::set<std::string> switches = kMapSwitches;
  switches.insert(kDataSwitches.begin(), kDataSwitches.end());
  for (const char* f : {"--resume", "--json", "--quiet", "--offroad-loss", "--no-offroad-loss"}) switches.insert(f);
  std::map<std::string, int> multi = kRecordingFlags;
  multi["--set"] = 1;
  Args args(argv, valued, switches, multi);
  if (args.has("--offroad-loss") && args.has("--no-offroad-loss"))
    throw UsageError("give at most one of --offroad-loss and --no-offroad-loss");
  return args;
}

// An environment variable as an integer flag's value (torchrun's WORLD_SIZE, RANK, MASTER_PORT).
long env_integer(const char* name, long fallback) {
  const char* v = std::getenv(name);
  if (!v || !*v) return fallback;
  long long x = 0;
  if (!csv::parse_int(v, x)) throw UsageError(std::string("$") + name + " '" + v + "' is not an integer");
  return static_cast<long>(x);
}

// --world-size N --rank R --master HOST:PORT --dist-timeout S --bucket-mb X, or torchrun's variables.
predictor::DistributedOptions distributed_options(const Args& args) {
  predictor::DistributedOptions d;
  d.world_size = static_cast<int>(args.has("--world-size") ? args.integer("--world-size", 1) : env_integer("WORLD_SIZE", 1));
  d.rank = static_cast<int>(args.has("--rank") ? args.integer("--rank", 0) : env_integer("RANK", 0));
  if (d.world_size < 1 || d.world_size > 1024) throw UsageError("--world-size must be 1..1024");
  if (d.rank < 0 || d.rank >= d.world_size)
    throw UsageError("--rank must be 0.." + std::to_string(d.world_size - 1) + " for a world of " + std::to_string(d.world_size));
  std::string master = args.get("--master", "");
  if (master.empty()) {
    const char* addr = std::getenv("MASTER_ADDR");
    master = std::string(addr && *addr ? addr : "127.0.0.1") + ":" + std::to_string(env_integer("MASTER_PORT", 29500));
  }
  const std::size_t colon = master.rfind(':');
  if (colon == std::string::npos || colon == 0) throw UsageError("--master wants HOST:PORT, got '" + master + "'");
  d.master_addr = master.substr(0, colon);
  long long port = 0;
  if (!csv::parse_int(std::string_view(master).substr(colon + 1), port) || port < 1 || port > 65535)
    throw UsageError("--master " + master + ": the port must be 1..65535");
  d.master_port = static_cast<int>(port);
  d.timeout_s = args.number("--dist-timeout", 300.0);
  if (!(d.timeout_s > 0.0)) throw UsageError("--dist-timeout must be positive (seconds)");
  d.bucket_mb = args.number("--bucket-mb", d.bucket_mb);
  if (!(d.bucket_mb >= 0.0 && d.bucket_mb <= 1024.0)) throw UsageError("--bucket-mb must be 0..1024 (MiB)");
  if (d.world_size == 1 && (args.has("--rank") || args.has("--master") || args.has("--dist-timeout") || args.has("--bucket-mb")))
    throw UsageError("--rank, --master, --dist-timeout and --bucket-mb need --world-size of 2 or more");
  return d;
}

// How to train (not what): epochs, batch, learning rate, seed, limits, files.
predictor::TrainOptions run_options(const Args& args) {
  predictor::TrainOptions options;
  options.out = args.get("--out", "model.catf");
  options.resume = args.has("--resume");
  if (options.resume && args.has("--init")) throw UsageError("--init starts a new run; --resume continues one: use one of them");
  options.epochs = static_cast<int>(args.integer("--epochs", 20));
  if (options.epochs < 1) throw UsageError("--epochs must be at least 1");
  options.batch = static_cast<int>(args.integer("--batch", 0));
  if (args.has("--batch") && options.batch < 2) throw UsageError("--batch must be at least 2");
  options.learning_rate = args.number("--lr", 0.0);
  if (args.has("--lr") && options.learning_rate <= 0.0) throw UsageError("--lr must be positive");
  options.warmup_epochs = static_cast<int>(args.integer("--warmup-epochs", -1));
  if (args.has("--warmup-epochs") && options.warmup_epochs < 0) throw UsageError("--warmup-epochs must be >= 0");
  const long seed = args.integer("--seed", 1);
  if (seed < 0) throw UsageError("--seed must be >= 0");
  options.seed = static_cast<std::uint64_t>(seed);
  options.max_minutes = args.number("--max-minutes", 0.0);
  if (options.max_minutes < 0.0) throw UsageError("--max-minutes must be >= 0");
  const long val_limit = args.integer("--val-limit", 0);
  if (val_limit < 0) throw UsageError("--val-limit must be >= 0");
  options.val_limit = static_cast<std::size_t>(val_limit);
  options.curves_png = args.get("--curves", options.out + ".png");
  options.replicas = static_cast<int>(args.integer("--replicas", 0));
  if (options.replicas < 0 || options.replicas > 64) throw UsageError("--replicas must be 0..64 (0: one per thread)");
  options.max_steps = args.integer("--max-steps", 0);
  if (options.max_steps < 0) throw UsageError("--max-steps must be >= 0 (0: no limit)");
  options.distributed = distributed_options(args);
  return options;
}

// The settings of the loss and of dropout, which a fine-tuning run may change too.
void apply_loss_flags(const Args& args, predictor::ModelConfig& config) {
  config.dropout = args.number("--dropout", config.dropout);
  config.offroad_margin = args.number("--offroad-margin", config.offroad_margin);
  if (args.has("--offroad-loss")) config.offroad_loss = true;
  if (args.has("--no-offroad-loss")) config.offroad_loss = false;
}

predictor::ModelConfig new_config(const Args& args);

// A resumed run: the interrupted run's configuration, which no flag may change.
predictor::ModelConfig resumed_config(const Args& args, const predictor::TrainOptions& options) {
  for (const char* f : {"--kind", "--preset", "--history", "--future", "--decoder-passes", "--decoder-chunk", "--activation",
                        "--offroad-margin", "--offroad-loss", "--no-offroad-loss", "--decoder", "--backbone", "--dropout"})
    if (args.has(f)) throw UsageError(std::string(f) + " cannot change a resumed run (its model file decides)");
  // Rank 0 hands its checkpoint to the others; one without the file (another machine) reads the
  // features the command line describes, which must fit it (train() checks).
  const std::string path = options.out + ".resume";
  if (options.distributed.rank > 0 && !std::filesystem::exists(path)) return new_config(args);
  return predictor::read_model_info(path).config;
}

// Fine-tuning a pretrained model: its architecture decides; the loss settings may change.
predictor::ModelConfig init_config(const Args& args, const std::string& init) {
  predictor::ModelConfig config = predictor::read_model_info(init).config;
  for (const char* f : {"--kind", "--preset", "--history", "--future", "--decoder-passes", "--decoder-chunk",
                        "--activation", "--decoder", "--backbone"})
    if (args.has(f)) throw UsageError(std::string(f) + " cannot change an --init model's architecture");
  apply_loss_flags(args, config);
  as_usage_error([&] { predictor::validate(config); });  // the flags' values, checked
  return config;
}

// A new run: a preset of a kind and the flags' overrides.
predictor::ModelConfig new_config(const Args& args) {
  predictor::ModelConfig config;
  try {
    config = predictor::make_config(predictor::parse_kind(args.get("--kind", "catf")), args.get("--preset", "cpu"));
  } catch (const predictor::PredictorError& e) {
    throw UsageError(e.what());
  }
  config.history = seconds_flag(args, "--history", config.history, config.dt);
  config.future = seconds_flag(args, "--future", config.future, config.dt);
  config.decoder_chunk = std::min(config.decoder_chunk, config.future);
  config.decoder_passes = static_cast<int>(args.integer("--decoder-passes", config.decoder_passes));
  config.decoder_chunk = static_cast<int>(args.integer("--decoder-chunk", config.decoder_chunk));
  config.activation = args.get("--activation", config.activation);
  config.decoder = args.get("--decoder", config.decoder);
  config.backbone = args.get("--backbone", config.backbone);
  apply_loss_flags(args, config);
  as_usage_error([&] { predictor::validate(config); });  // the flags' values, checked
  return config;
}

// --set KEY=VALUE: any configuration field (docs/design.md lists them), after everything else.
void apply_set_flags(const Args& args, bool resume, predictor::ModelConfig& config) {
  if (!args.has("--set")) return;
  if (resume) throw UsageError("--set cannot change a resumed run (its model file decides)");
  std::string text = predictor::to_text(config);
  for (const std::string& kv : args.all("--set")) {
    if (kv.find('=') == std::string::npos || kv.find_first_of("\r\n") != std::string::npos)
      throw UsageError("--set wants KEY=VALUE on one line, got '" + kv + "'");
    text += kv + "\n";
  }
  try {
    config = predictor::config_from_text(text, "--set");
  } catch (const predictor::PredictorError& e) {
    throw UsageError(e.what());
  }
}

// The configuration: a preset of a kind and overrides, or the interrupted run's, or the --init
// model's; then --set.
predictor::ModelConfig model_config(const Args& args, predictor::TrainOptions& options) {
  predictor::ModelConfig config;
  if (options.resume) {
    config = resumed_config(args, options);
  } else if (args.has("--init")) {
    options.init = args.get("--init", "");
    config = init_config(args, options.init);
  } else {
    config = new_config(args);
  }
  apply_set_flags(args, options.resume, config);
  return config;
}

// What training reads: the features, and per map its index and (with the off-road loss) its
// signed distance field, owned here. Moving it keeps the maps' addresses: they live on the heap.
struct TrainingInputs {
  std::unique_ptr<predictor::SampleSource> loaded;
  std::vector<std::unique_ptr<feasibility::SignedDistanceField>> sdfs;
  predictor::TrainData data;
  double prepare_s = 0.0;
};

TrainingInputs load_training_inputs(const Args& args, const predictor::ModelConfig& config) {
  const auto t0 = std::chrono::steady_clock::now();
  const long max_samples = args.integer("--max-samples", 0);
  if (max_samples < 0) throw UsageError("--max-samples must be >= 0");
  TrainingInputs in{load_data(args, predictor::FeatureSpec::of(config, true)), {}, {}, 0.0};
  in.data.description = in.loaded->description();
  in.data.train = in.loaded->features(dataset::Split::Train, static_cast<std::size_t>(max_samples), &in.data.train_visits);
  in.data.val = in.loaded->features(dataset::Split::Val);
  if (config.offroad_loss) in.sdfs = in.loaded->sdfs(config.unknown_outside_map);
  const std::vector<const map::GridIndex*> indexes = in.loaded->indexes();
  for (std::size_t m = 0; m < indexes.size(); ++m)
    in.data.maps.push_back({indexes[m], in.sdfs.empty() ? nullptr : in.sdfs[m].get()});
  in.prepare_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return in;
}

// Progress on stderr: a bar redrawn in place on a terminal, a line per epoch otherwise.
class ProgressPrinter {
 public:
  ProgressPrinter(bool quiet, std::size_t hypotheses) : quiet_(quiet), hypotheses_(hypotheses) {}

  void operator()(const predictor::TrainProgress& p) {
    if (quiet_) return;
    if (p.epoch_end) {
      epoch_line(p);
      return;
    }
    const auto now = std::chrono::steady_clock::now();
    if (!tty_ || now - last_draw_ < std::chrono::milliseconds(250)) return;
    last_draw_ = now;
    bar(p);
  }

 private:
  void epoch_line(const predictor::TrainProgress& p) const {
    const std::size_t K = hypotheses_;
    std::fprintf(stderr, "%sepoch %d/%d  loss %.4g  L_c %.4g  L_o %.3g  val minADE_1 %.3f minADE_%zu %.3f minFDE_%zu %.3f r_o,1 %.4f  %.0f samples/s%s\n",
                 tty_ ? "\r\033[K" : "", p.epoch, p.epochs, p.loss, p.nll, p.offroad, p.val.ade(1), K, p.val.ade(K), K,
                 p.val.fde(K), p.val.offroad(1), p.samples_per_s, p.improved ? "  (best, saved)" : "");
  }

  static void bar(const predictor::TrainProgress& p) {
    const int width = 24;
    const int filled = static_cast<int>(width * p.done / std::max<std::size_t>(p.total, 1));
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.resize(width, '.');
    std::fprintf(stderr, "\r\033[Kepoch %d/%d [%s] %3.0f%%  loss %.4g  %.0f samples/s  ETA %s", p.epoch, p.epochs,
                 bar.c_str(), 100.0 * p.done / std::max<std::size_t>(p.total, 1), p.loss, p.samples_per_s,
                 duration(p.eta_s).c_str());
  }

  const bool quiet_;
  const std::size_t hypotheses_;
  const bool tty_ = ::isatty(2);
  std::chrono::steady_clock::time_point last_draw_ = std::chrono::steady_clock::now() - std::chrono::seconds(10);
};

// train() with SIGINT and SIGTERM asking it to stop after saving the last finished epoch; the
// previous handlers come back however it ends.
predictor::TrainReport train_until_done_or_interrupted(const predictor::TrainData& data, predictor::TrainOptions& options) {
  g_interrupted = 0;
  auto previous = std::signal(SIGINT, on_signal);
  auto previous_term = std::signal(SIGTERM, on_signal);
  options.interrupted = [] { return g_interrupted != 0; };
  predictor::TrainReport report;
  try {
    report = predictor::train(data, options);
  } catch (...) {
    std::signal(SIGINT, previous);
    std::signal(SIGTERM, previous_term);
    throw;
  }
  std::signal(SIGINT, previous);
  std::signal(SIGTERM, previous_term);
  return report;
}

void print_data_line(const predictor::ModelConfig& config, const TrainingInputs& in, int threads,
                     const predictor::DistributedOptions& d) {
  const std::string world = d.world_size > 1 ? ", rank 0 of " + std::to_string(d.world_size) + " (master " + d.master_addr +
                                                   ":" + std::to_string(d.master_port) + ")"
                                             : "";
  const std::size_t visits = in.data.train_visits.empty() ? in.data.train.count : in.data.train_visits.size();
  const std::string weighted = visits == in.data.train.count ? "" : " (" + std::to_string(visits) + " visits by weight)";
  std::fprintf(stderr, "train: %s %s, %zu training%s and %zu validation samples (%.1f MB of features, %.1f s), %d libtorch threads%s%s\n",
               predictor::kind_name(config.kind), config.preset.c_str(), in.data.train.count, weighted.c_str(), in.data.val.count,
               (in.data.train.bytes() + in.data.val.bytes()) / 1e6, in.prepare_s, threads, world.c_str(),
               predictor::passive_wait_policy() ? "" : " (OMP_WAIT_POLICY=PASSIVE allows more; docs/cli.md, \"Threads\")");
}

// The last line on stderr (unless quiet) and, with --json, the summary on stdout.
void print_summary(const Args& args, bool quiet, const predictor::TrainOptions& options,
                   const predictor::ModelConfig& config, const TrainingInputs& in, int threads,
                   const predictor::TrainReport& report) {
  if (!quiet)
    std::fprintf(stderr, "train: best epoch %d of %d, model %s, curves %s, %.1f s\n", report.best_epoch,
                 report.last_epoch, options.out.c_str(), options.curves_png.c_str(), report.seconds);
  // Every rank prints its own line: the all-reduce waits of both ranks tell a slow rank from a slow collective.
  if (args.has("--json")) {
    json::Writer out;
    out.begin_object().field("model", options.out).field("kind", predictor::kind_name(config.kind));
    out.field("preset", config.preset);
    out.field("train_samples", in.data.train_visits.empty() ? in.data.train.count : in.data.train_visits.size());
    out.field("val_samples", in.data.val.count).field("threads", threads).field_fixed("prepare_s", in.prepare_s, 3);
    out.field("rank", options.distributed.rank).key("report");
    report.json(out);
    print_json(out.end_object());
  }
}

}  // namespace

int cmd_train(const std::vector<std::string>& argv) {
  const Args args = parse_train_flags(argv);
  predictor::TrainOptions options = run_options(args);
  const predictor::ModelConfig config = model_config(args, options);
  options.model = config;
  predictor::tune_allocator();
  const int threads = set_threads_flag(args);

  TrainingInputs in = load_training_inputs(args, config);
  const bool quiet = args.has("--quiet") || options.distributed.rank > 0;  // rank 0 reports
  if (!quiet) print_data_line(config, in, threads, options.distributed);
  if (in.data.train.count < 2) in.loaded->no_samples("train");

  ProgressPrinter progress(quiet, static_cast<std::size_t>(config.hypotheses()));
  options.progress = [&progress](const predictor::TrainProgress& p) { progress(p); };
  const predictor::TrainReport report = train_until_done_or_interrupted(in.data, options);
  if (report.interrupted) {
    std::fprintf(stderr, "\ntrain: interrupted; %d epochs are saved in %s.resume: run again with --resume\n",
                 report.last_epoch, options.out.c_str());
    return 130;
  }
  print_summary(args, quiet, options, config, in, threads, report);
  return 0;
}

}  // namespace catf::cli
