// catf model-info: what a model file is (kind, preset, parameters), the L2 norm of its weights
// and its checksum, e.g. to compare the models of two training runs.

#include <cstdio>

#include "catf/common/checksum.h"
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
  const std::string checksum = checksum_hex(predictor::model_checksum(path));
  if (args.has("--json")) {
    json::Writer out;
    out.begin_object().field("model", path).field("kind", predictor::kind_name(c.kind)).field("preset", c.preset);
    out.field("parameters", model.parameters()).field("param_l2", model.parameter_l2()).field("checksum", checksum);
    out.array("loss_weights", model.loss_weights()).key("config");
    predictor::to_json(out, c);
    print_json(out.end_object());
    return 0;
  }
  std::printf("%s: %s, preset %s, %zu parameters, L2 norm %.9g, checksum %s\n", path.c_str(), predictor::kind_name(c.kind),
              c.preset.c_str(), model.parameters(), model.parameter_l2(), checksum.c_str());
  return 0;
}

}  // namespace catf::cli
