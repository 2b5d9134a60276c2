// One function per subcommand; each returns the process exit status. The commands that run a
// network (train, predict, eval, calibrate, ensemble, model-info, demo) live in catf-predict, which links libtorch; catf runs the
// others itself and hands those to catf-predict, so that it starts without loading libtorch.
#pragma once

#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "catf/common/json.h"

namespace catf::cli {

// A command's --json answer: the writer's finished text and a newline, on stdout.
inline void print_json(json::Writer& out) {
  const std::string text = out.take() + "\n";
  std::fwrite(text.data(), 1, text.size(), stdout);
}

int cmd_query(const std::vector<std::string>& args);
int cmd_map_info(const std::vector<std::string>& args);
int cmd_index(const std::vector<std::string>& args);
int cmd_offroad_rate(const std::vector<std::string>& args);
int cmd_feasibility(const std::vector<std::string>& args);
int cmd_metrics(const std::vector<std::string>& args);
int cmd_filter(const std::vector<std::string>& args);
int cmd_dataset(const std::vector<std::string>& args);
int cmd_generate(const std::vector<std::string>& args);
int cmd_render(const std::vector<std::string>& args);
int cmd_view(const std::vector<std::string>& args);
int map_demo(const std::vector<std::string>& args);  // catf demo --map FILE

// In catf-predict.
int cmd_train(const std::vector<std::string>& args);
int cmd_predict(const std::vector<std::string>& args);
int cmd_eval(const std::vector<std::string>& args);
int cmd_calibrate(const std::vector<std::string>& args);
int cmd_ensemble(const std::vector<std::string>& args);
int cmd_model_info(const std::vector<std::string>& args);
int cmd_demo(const std::vector<std::string>& args);

using Command = std::function<int(const std::vector<std::string>&)>;
// The process of either executable: help, version, the command named by argv[1] among
// `commands` (or handed to `elsewhere` when it is not among them), errors printed as one line
// with exit status 2 (usage) or 1 (anything else).
int run_main(int argc, char** argv, const std::vector<std::pair<std::string, Command>>& commands,
             const std::function<int(int, char**)>& elsewhere);

}  // namespace catf::cli
