// Training throughput: samples per second of one training epoch (forward, losses, backward,
// optimiser step) over precomputed features with cached rasters, for a configuration and, in the
// same run, for a reference configuration. One JSON line each, then one comparing them with the
// target (1,000 samples/s for the cpu preset, batch 64, 2 threads).
//
//   train_bench [--quick] [--samples N] [--batch 64] [--threads 2] [--replicas R] [--kind catf]
//               [--preset cpu] [--set key=value]... [--reference key=value]...
// --set overrides fields of the measured configuration (ModelConfig keys); --reference those of
// the reference (default: the cpu preset before this benchmark existed: the autoregressive
// decoder with two passes, the MobileNetV3 backbone, intra-op threads). --replicas: data-parallel
// copies for the measured run (default 0: one per thread; the reference always runs one).
// --quick: 256 samples (a smoke test).
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "catf/dataset/town.h"
#include "catf/map/grid_index.h"
#include "catf/predictor/data.h"
#include "catf/predictor/predictor.h"
#include "catf/predictor/train.h"

namespace {

namespace cp = catf::predictor;

cp::ModelConfig with_overrides(const cp::ModelConfig& base, const std::vector<std::string>& sets) {
  std::string text = cp::to_text(base);
  for (const std::string& s : sets) text += s + "\n";
  return cp::config_from_text(text, "train_bench --set");
}

struct Measured {
  double samples_per_s = 0.0;
  std::size_t parameters = 0;
};

Measured measure(const cp::ModelConfig& config, const cp::TrainData& data, int batch, int replicas) {
  cp::TrainOptions o;
  o.model = config;
  o.replicas = replicas;
  o.epochs = 1;
  o.batch = batch;
  o.out = "/tmp/catf_train_bench_" + std::to_string(::getpid()) + ".catf";
  o.curves_png.clear();
  o.val_limit = 2;
  const cp::TrainReport r = cp::train(data, o);
  std::remove(o.out.c_str());
  std::remove((o.out + ".resume").c_str());
  return {r.history.at(0).samples_per_s, r.parameters};
}

}  // namespace

int main(int argc, char** argv) {
  try {
    setenv("OMP_WAIT_POLICY", "PASSIVE", 0);  // before libgomp starts (docs/cli.md, "Threads")
    std::size_t samples = 3200;
    int batch = 64, threads = 2, replicas = 0;
    std::string kind = "catf", preset = "cpu";
    std::vector<std::string> sets, reference = {"decoder=autoregressive", "decoder_passes=2", "backbone=mnv3_tiny",
                                                "ffn=256"};
    bool reference_given = false;
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      const auto value = [&] {
        if (i + 1 >= argc) {
          std::fprintf(stderr, "train_bench: %s needs a value\n", a.c_str());
          std::exit(2);
        }
        return std::string(argv[++i]);
      };
      if (a == "--quick") samples = 256;
      else if (a == "--samples") samples = std::strtoul(value().c_str(), nullptr, 10);
      else if (a == "--batch") batch = std::atoi(value().c_str());
      else if (a == "--threads") threads = std::atoi(value().c_str());
      else if (a == "--replicas") replicas = std::atoi(value().c_str());
      else if (a == "--kind") kind = value();
      else if (a == "--preset") preset = value();
      else if (a == "--set") sets.push_back(value());
      else if (a == "--reference") {
        if (!reference_given) reference.clear();
        reference_given = true;
        reference.push_back(value());
      } else {
        std::fprintf(stderr,
                     "usage: train_bench [--quick] [--samples N] [--batch B] [--threads T] [--kind K] [--preset P] "
                     "[--replicas R] [--set key=value]... [--reference key=value]...\n");
        return 2;
      }
    }
    cp::tune_allocator();
    cp::flush_denormals();
    const int used_threads = cp::set_threads(threads);
    const cp::ModelConfig base = cp::make_config(cp::parse_kind(kind), preset);
    const cp::ModelConfig measured = with_overrides(base, sets), ref = with_overrides(base, reference);

    // Features of a synthetic town, rendered once (the cache's role in real training).
    catf::dataset::TownOptions town;
    town.seed = 1;
    const catf::dataset::Town t = catf::dataset::generate_town(town);
    const catf::map::GridIndex index = catf::map::GridIndex::build(t.map);
    const std::vector<catf::dataset::Recording> recordings = {t.tracks};
    const std::vector<cp::DataSource> sources = {{"town", &t.map, &index, &recordings}};
    cp::DataOptions options;
    options.max_samples = samples;
    cp::TrainData data;
    data.train = cp::split_features(sources, cp::FeatureSpec::of(measured, true), catf::dataset::Split::Train, options);
    options.max_samples = 8;
    data.val = cp::split_features(sources, cp::FeatureSpec::of(measured, true), catf::dataset::Split::Val, options);
    const catf::feasibility::SignedDistanceField sdf = cp::build_sdf(index, 0.0, 0, measured.unknown_outside_map);
    data.maps.push_back({&index, &sdf});

    double speeds[2] = {0.0, 0.0};
    const cp::ModelConfig* configs[2] = {&measured, &ref};
    for (int k = 0; k < 2; ++k) {
      const Measured m = measure(*configs[k], data, batch, k == 0 ? replicas : 1);
      speeds[k] = m.samples_per_s;
      std::printf("{\"bench\":\"train\",\"role\":\"%s\",\"kind\":\"%s\",\"preset\":\"%s\",\"batch\":%d,\"threads\":%d,"
                  "\"replicas\":%d,\"samples\":%zu,\"parameters\":%zu,\"train_samples_per_s\":%.1f,\"config\":%s}\n",
                  k == 0 ? "measured" : "reference", kind.c_str(), preset.c_str(), batch, used_threads,
                  k == 0 ? (replicas > 0 ? replicas : used_threads) : 1, data.train.count,
                  m.parameters, m.samples_per_s, cp::to_json(*configs[k]).c_str());
      std::fflush(stdout);
    }
    const double target = preset == "cpu" ? 1000.0 : 0.0;
    std::printf("{\"compare\":\"measured_vs_reference\",\"train_samples_per_s\":%.1f,\"reference_samples_per_s\":%.1f,"
                "\"speedup\":%.2f,\"target_samples_per_s\":%.0f,\"meets_target\":%s}\n",
                speeds[0], speeds[1], speeds[0] / std::max(1e-9, speeds[1]), target,
                speeds[0] >= target ? "true" : "false");
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "train_bench: %s\n", e.what());
    return 1;
  }
}
