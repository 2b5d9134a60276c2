// catf model-info: what a model file is (kind, preset, parameters), the L2 norm of its weights
// and its checksum, e.g. to compare the models of two training runs.

#include <cinttypes>
#include <cstdio>

#include "catf/predictor/predictor.h"
#include "commands.h"
#include "data_flags.h"

namespace catf::cli {

int cmd_model_info(const std::vector<std::string>& argv) {
  std::vector<std::string> flags, names;
  for (const std::string& a : argv) (a.rfind("-", 0) == 0 ? flags : names).push_back(a);
  const Args args(flags, {}, {"--json"});
  if (names.size() != 1) throw UsageError("model-info takes one model: a file or a bundled model's name");
  const std::string path = model_path(names[0]);
  const predictor::Predictor model = predictor::Predictor::load(path);
  const predictor::ModelConfig& c = model.config();
  char checksum[17];
  std::snprintf(checksum, sizeof checksum, "%016" PRIx64, predictor::model_checksum(path));
  if (args.has("--json")) {
    std::string weights;
    for (double w : model.loss_weights()) weights += (weights.empty() ? "" : ",") + json_number(w);
    std::printf("{\"model\":%s,\"kind\":\"%s\",\"preset\":%s,\"parameters\":%zu,\"param_l2\":%s,\"checksum\":\"%s\",\"loss_weights\":[%s],\"config\":%s}\n",
                json_string(path).c_str(), predictor::kind_name(c.kind), json_string(c.preset).c_str(), model.parameters(),
                json_number(model.parameter_l2()).c_str(), checksum, weights.c_str(), predictor::to_json(c).c_str());
    return 0;
  }
  std::printf("%s: %s, preset %s, %zu parameters, L2 norm %.9g, checksum %s\n", path.c_str(), predictor::kind_name(c.kind),
              c.preset.c_str(), model.parameters(), model.parameter_l2(), checksum);
  return 0;
}

}  // namespace catf::cli
