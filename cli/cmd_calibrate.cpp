// catf calibrate: a queries-decoder model's outputs chosen by coverage, with their rank
// confidences measured on a split it was not trained on (predictor::calibrate_ranks).

#include <cstdio>
#include <map>

#include "catf/predictor/predictor.h"
#include "commands.h"
#include "data_flags.h"
#include "map_source.h"

namespace catf::cli {

int cmd_calibrate(const std::vector<std::string>& argv) {
  std::set<std::string> valued = kMapFlags;
  valued.insert(kDataFlags.begin(), kDataFlags.end());
  for (const char* f : {"--model", "--split", "--max-samples", "--threads", "--out"}) valued.insert(f);
  std::set<std::string> switches = kMapSwitches;
  switches.insert(kDataSwitches.begin(), kDataSwitches.end());
  switches.insert("--json");
  std::map<std::string, int> multi = kRecordingFlags;
  multi["--set"] = 1;
  const Args args(argv, valued, switches, multi);
  if (!args.has("--out")) throw UsageError("--out FILE is required (the calibrated model)");
  const dataset::Split split = split_flag(args, "val");
  const long max_samples = args.integer("--max-samples", 0);
  if (max_samples < 0) throw UsageError("--max-samples must be >= 0");
  const std::string name = args.get("--model", predictor::kDefaultModel);
  if (name == "cv") throw UsageError("--model cv has nothing to calibrate");

  predictor::tune_allocator();
  set_threads_flag(args);
  const std::string path = model_path(name);
  const predictor::ModelInfo info = predictor::read_model_info(path);
  try {  // a refused --set is a usage error, found before any data is read
    predictor::with_selection(info.config, args.all("--set"));
  } catch (const predictor::PredictorError& e) {
    throw UsageError(e.what());
  }
  const std::unique_ptr<predictor::SampleSource> data = load_data(args, predictor::FeatureSpec::of(info.config, true));
  const predictor::Features features = data->features(split, static_cast<std::size_t>(max_samples));
  if (features.count == 0) data->no_samples(args.get("--split", "val"));
  const std::vector<double> q = predictor::calibrate_ranks(path, features, args.get("--out"), 256, args.all("--set"));
  const auto list = [](const std::vector<double>& values) {
    std::string out;
    for (double v : values) out += (out.empty() ? "" : ",") + json::number(v);
    return out;
  };
  const predictor::ModelConfig calibrated = predictor::read_model_info(args.get("--out")).config;
  if (args.has("--json")) {
    json::Writer out;
    out.begin_object().field("model", path).field("out", args.get("--out")).field("samples", features.count);
    out.field("split", args.get("--split", "val")).array("rank_confidences", q);
    out.array("stay_probabilities", calibrated.stay_probabilities).field("confidences", calibrated.confidences);
    print_json(out.array("top_confidences", calibrated.top_confidences).end_object());
    return 0;
  }
  std::printf("%s: outputs chosen by coverage, rank confidences %s (from %zu samples of the %s split, %s)\n",
              args.get("--out").c_str(), list(q).c_str(), features.count, args.get("--split", "val").c_str(),
              data->description().c_str());
  if (!calibrated.stay_probabilities.empty())
    std::printf("stopped agents stay, by speed bin: %s\n", list(calibrated.stay_probabilities).c_str());
  if (calibrated.confidences == "calibrated")
    std::printf("first output's confidence, by its mass: %s\n", list(calibrated.top_confidences).c_str());
  return 0;
}

}  // namespace catf::cli
