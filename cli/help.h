// Every command's help: usage, each flag with its default and meaning, one example. What
// `catf --help`, `catf help CMD` and `catf CMD --help` print (docs/cli.md has the long form).
#pragma once

#include <string>
#include <vector>

namespace catf::cli {

struct FlagHelp {
  const char* flag;     // "--map FILE"
  const char* meaning;  // with the default where there is one
};

struct CommandHelp {
  const char* name;     // "query", "dataset stats"
  const char* summary;  // one line
  const char* usage;
  std::vector<FlagHelp> flags;
  const char* example;
  bool predictor;       // runs a network: the catf-predict executable (libtorch)
};

const std::vector<CommandHelp>& command_help();
// The entry for a command name, or null.
const CommandHelp* find_help(const std::string& name);
std::string format_help(const CommandHelp& help);
std::string format_overview();  // every command, one line each

// Is --help or -h among the arguments?
bool wants_help(const std::vector<std::string>& args);

}  // namespace catf::cli
