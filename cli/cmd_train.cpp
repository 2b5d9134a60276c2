// catf train: trains CATF, CATF_l or a baseline on a synthetic town (the default) or on a map and
// its tracks, with a progress bar, validation each epoch, the best model kept and --resume.

#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <map>
#include <memory>
#include <sstream>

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

}  // namespace

int cmd_train(const std::vector<std::string>& argv) {
  std::set<std::string> valued = kMapFlags;
  valued.insert(kDataFlags.begin(), kDataFlags.end());
  for (const char* f : {"--kind", "--preset", "--epochs", "--batch", "--lr", "--warmup-epochs", "--seed", "--threads",
                        "--history", "--future", "--max-samples", "--val-limit", "--max-minutes", "--out",
                        "--curves", "--decoder-passes", "--decoder-chunk", "--activation", "--offroad-margin", "--init",
                        "--replicas", "--decoder", "--backbone", "--dropout"})
    valued.insert(f);
  std::set<std::string> switches = kMapSwitches;
  switches.insert(kDataSwitches.begin(), kDataSwitches.end());
  for (const char* f : {"--resume", "--json", "--quiet", "--offroad-loss", "--no-offroad-loss"}) switches.insert(f);
  std::map<std::string, int> multi = kRecordingFlags;
  multi["--set"] = 1;
  const Args args(argv, valued, switches, multi);
  if (args.has("--offroad-loss") && args.has("--no-offroad-loss"))
    throw UsageError("give at most one of --offroad-loss and --no-offroad-loss");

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

  // The configuration: a preset of a kind and overrides, or the interrupted run's.
  predictor::ModelConfig config;
  if (options.resume) {
    config = predictor::read_model_info(options.out + ".resume").config;
    for (const char* f : {"--kind", "--preset", "--history", "--future", "--decoder-passes", "--decoder-chunk", "--activation",
                          "--offroad-margin", "--offroad-loss", "--no-offroad-loss", "--decoder", "--backbone", "--dropout"})
      if (args.has(f)) throw UsageError(std::string(f) + " cannot change a resumed run (its model file decides)");
  } else if (args.has("--init")) {
    // Fine-tuning a pretrained model: its architecture decides; the loss settings may change.
    options.init = args.get("--init", "");
    config = predictor::read_model_info(options.init).config;
    for (const char* f : {"--kind", "--preset", "--history", "--future", "--decoder-passes", "--decoder-chunk",
                          "--activation", "--decoder", "--backbone"})
      if (args.has(f)) throw UsageError(std::string(f) + " cannot change an --init model's architecture");
    config.dropout = args.number("--dropout", config.dropout);
    config.offroad_margin = args.number("--offroad-margin", config.offroad_margin);
    if (args.has("--offroad-loss")) config.offroad_loss = true;
    if (args.has("--no-offroad-loss")) config.offroad_loss = false;
    predictor::validate(config);
  } else {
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
    config.dropout = args.number("--dropout", config.dropout);
    config.offroad_margin = args.number("--offroad-margin", config.offroad_margin);
    if (args.has("--offroad-loss")) config.offroad_loss = true;
    if (args.has("--no-offroad-loss")) config.offroad_loss = false;
    predictor::validate(config);
  }
  // --set KEY=VALUE: any configuration field (docs/design.md lists them), after everything else.
  if (args.has("--set")) {
    if (options.resume) throw UsageError("--set cannot change a resumed run (its model file decides)");
    std::string text = predictor::to_text(config);
    for (const std::string& kv : args.all("--set")) {
      if (kv.find('=') == std::string::npos) throw UsageError("--set wants KEY=VALUE, got '" + kv + "'");
      text += kv + "\n";
    }
    try {
      config = predictor::config_from_text(text, "--set");
    } catch (const predictor::PredictorError& e) {
      throw UsageError(e.what());
    }
  }
  options.model = config;
  predictor::tune_allocator();
  const int threads = predictor::set_threads(static_cast<int>(args.integer("--threads", 0)));

  // The data.
  const auto t0 = std::chrono::steady_clock::now();
  const long max_samples = args.integer("--max-samples", 0);
  if (max_samples < 0) throw UsageError("--max-samples must be >= 0");
  LoadedData loaded = load_data(args, predictor::FeatureSpec::of(config, true));
  predictor::TrainData data;
  data.description = loaded.description;
  data.train = loaded.features(dataset::Split::Train, static_cast<std::size_t>(max_samples));
  data.val = loaded.features(dataset::Split::Val);
  std::vector<std::unique_ptr<feasibility::SignedDistanceField>> sdfs;
  if (config.offroad_loss) sdfs = loaded.sdfs(config.unknown_outside_map);
  const std::vector<const map::GridIndex*> indexes = loaded.indexes();
  for (std::size_t m = 0; m < indexes.size(); ++m) data.maps.push_back({indexes[m], sdfs.empty() ? nullptr : sdfs[m].get()});
  const double prep_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const bool quiet = args.has("--quiet");
  if (!quiet)
    std::fprintf(stderr, "train: %s %s, %zu training and %zu validation samples (%.1f MB of features, %.1f s), %d libtorch threads%s\n",
                 predictor::kind_name(config.kind), config.preset.c_str(), data.train.count, data.val.count,
                 (data.train.bytes() + data.val.bytes()) / 1e6, prep_s, threads,
                 predictor::passive_wait_policy() ? "" : " (OMP_WAIT_POLICY=PASSIVE allows more; docs/cli.md, \"Threads\")");
  if (data.train.count < 2) loaded.no_samples("train");

  // Progress on stderr: a bar redrawn in place on a terminal, a line per epoch otherwise.
  const bool tty = ::isatty(2);
  auto last_draw = std::chrono::steady_clock::now() - std::chrono::seconds(10);
  options.progress = [&](const predictor::TrainProgress& p) {
    if (quiet) return;
    if (p.epoch_end) {
      const std::size_t K = static_cast<std::size_t>(config.hypotheses());
      std::fprintf(stderr, "%sepoch %d/%d  loss %.4g  L_c %.4g  L_o %.3g  val minADE_1 %.3f minADE_%zu %.3f minFDE_%zu %.3f r_o,1 %.4f  %.0f samples/s%s\n",
                   tty ? "\r\033[K" : "", p.epoch, p.epochs, p.loss, p.nll, p.offroad, p.val.ade(1), K, p.val.ade(K), K,
                   p.val.fde(K), p.val.offroad(1), p.samples_per_s, p.improved ? "  (best, saved)" : "");
      return;
    }
    const auto now = std::chrono::steady_clock::now();
    if (!tty || now - last_draw < std::chrono::milliseconds(250)) return;
    last_draw = now;
    const int width = 24;
    const int filled = static_cast<int>(width * p.done / std::max<std::size_t>(p.total, 1));
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.resize(width, '.');
    std::fprintf(stderr, "\r\033[Kepoch %d/%d [%s] %3.0f%%  loss %.4g  %.0f samples/s  ETA %s", p.epoch, p.epochs,
                 bar.c_str(), 100.0 * p.done / std::max<std::size_t>(p.total, 1), p.loss, p.samples_per_s,
                 duration(p.eta_s).c_str());
  };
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
  if (report.interrupted) {
    std::fprintf(stderr, "\ntrain: interrupted; %d epochs are saved in %s.resume: run again with --resume\n",
                 report.last_epoch, options.out.c_str());
    return 130;
  }
  if (!quiet)
    std::fprintf(stderr, "train: best epoch %d of %d, model %s, curves %s, %.1f s\n", report.best_epoch,
                 report.last_epoch, options.out.c_str(), options.curves_png.c_str(), report.seconds);
  if (args.has("--json"))
    std::printf("{\"model\":%s,\"kind\":\"%s\",\"preset\":\"%s\",\"train_samples\":%zu,\"val_samples\":%zu,"
                "\"threads\":%d,\"prepare_s\":%.3f,\"report\":%s}\n",
                json_string(options.out).c_str(), predictor::kind_name(config.kind), config.preset.c_str(),
                data.train.count, data.val.count, threads, prep_s, report.json().c_str());
  return 0;
}

}  // namespace catf::cli

