// Flags shared by catf offroad-rate, metrics and filter: reading predictions, the obstacle layer.
#pragma once


#include <memory>
#include <optional>
#include <set>
#include <string>

#include "args.h"
#include "catf/common/json.h"
#include "catf/feasibility/feasibility.h"
#include "catf/feasibility/filter.h"
#include "catf/feasibility/obstacles.h"
#include "catf/feasibility/plausibility.h"
#include "catf/feasibility/predictions.h"

namespace catf::cli {

// --pred, --agents, --renormalize, --absolute.
inline const std::set<std::string> kPredFlags = {"--pred", "--agents"};
inline const std::set<std::string> kPredSwitches = {"--renormalize", "--absolute"};
// --obstacles, --footprint, --ground-z, --z-min, --z-max, --threads, --unmapped.
inline const std::set<std::string> kCheckFlags = {"--obstacles", "--footprint", "--ground-z", "--z-min", "--z-max",
                                                  "--threads", "--unmapped"};

// --unmapped count|exclude (default count).
feasibility::Unmapped unmapped_flag(const Args& args);

// Reads --pred (either format). For l5kit offsets it needs --agents or --absolute (usage error).
feasibility::Predictions read_predictions_flag(const Args& args);
// The same for one of several --pred files.
feasibility::Predictions read_predictions_file(const Args& args, const std::string& path);

// Checks positions against the map (feasibility/plausibility.h): a warning on stderr, naming
// `data` and --map, when too many are outside its extent or off its road.
feasibility::Plausibility check_plausible(const Args& args, const map::GridIndex& index,
                                          const std::vector<map::Point>& positions, const std::string& data,
                                          const std::string& what);

// The obstacle layer named by --obstacles (if any) and the check options for it.
struct Checks {
  std::unique_ptr<feasibility::ObstacleLayer> obstacles;  // on the heap: options points at it
  feasibility::CheckOptions options;
};
Checks check_options(const Args& args);

// The filter's flags: --lambda, --keep, --kinematic-weight, --collision-weight, --tolerance,
// --protect-first, --snap (valued) and --hard.
inline const std::set<std::string> kFilterFlags = {"--lambda", "--keep", "--kinematic-weight", "--collision-weight",
                                                   "--tolerance", "--protect-first", "--snap"};
// Reads them (usage errors for bad values). `needs` (e.g. "--filter"): when not empty and not
// given, any of them is a usage error naming it.
feasibility::FilterOptions filter_options_flag(const Args& args, const std::string& needs = "");

// Positive integer flag, or the fallback.
std::size_t count_flag(const Args& args, const std::string& flag, std::size_t fallback, bool allow_zero = false);

}  // namespace catf::cli

