// catf ensemble: separately trained models of one configuration joined into one model file
// whose outputs are chosen by coverage from all the members' hypotheses (predictor::join_ensemble).

#include <cstdio>

#include "catf/predictor/predictor.h"
#include "commands.h"
#include "data_flags.h"

namespace catf::cli {

int cmd_ensemble(const std::vector<std::string>& argv) {
  std::vector<std::string> flags, names;
  for (std::size_t i = 0; i < argv.size(); ++i) {
    if ((argv[i] == "--out" || argv[i] == "--member") && i + 1 < argv.size()) {
      flags.push_back(argv[i]);
      flags.push_back(argv[++i]);
    } else {
      (argv[i].rfind("-", 0) == 0 ? flags : names).push_back(argv[i]);
    }
  }
  const Args args(flags, {"--out", "--member"}, {"--json"});
  if (!args.has("--out")) throw UsageError("--out FILE is required (the ensemble model)");
  if (args.has("--member")) {  // one member of an ensemble, alone
    if (names.size() != 1) throw UsageError("--member K takes one ensemble model");
    const long k = args.integer("--member", 0);
    if (k < 0 || k > 15) throw UsageError("--member must be 0..15");
    const std::string path = model_path(names[0]);
    const predictor::ModelConfig one = predictor::ensemble_member(path, static_cast<int>(k), args.get("--out"));
    if (args.has("--json")) {
      json::Writer out;
      out.begin_object().field("out", args.get("--out")).field("ensemble", path).field("member", k);
      print_json(out.field("kind", predictor::kind_name(one.kind)).end_object());
    } else {
      std::printf("%s: member %ld of %s, its rank confidences linear until catf calibrate measures them\n",
                  args.get("--out").c_str(), k, path.c_str());
    }
    return 0;
  }
  if (names.size() < 2 || names.size() > 16) throw UsageError("ensemble takes 2..16 models");
  std::vector<std::string> paths;
  for (const std::string& n : names) paths.push_back(model_path(n));
  const predictor::ModelConfig config = predictor::join_ensemble(paths, args.get("--out"));
  const predictor::Predictor model = predictor::Predictor::load(args.get("--out"));
  if (args.has("--json")) {
    json::Writer out;
    out.begin_object().field("out", args.get("--out")).array("members", paths).field("parameters", model.parameters());
    print_json(out.field("kind", predictor::kind_name(config.kind)).end_object());
    return 0;
  }
  std::printf("%s: an ensemble of %zu %s models, %zu parameters; its rank confidences are linear until "
              "catf calibrate --model %s measures them\n",
              args.get("--out").c_str(), paths.size(), predictor::kind_name(config.kind), model.parameters(),
              args.get("--out").c_str());
  return 0;
}

}  // namespace catf::cli
