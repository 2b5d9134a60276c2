// The flags of the commands that read samples (train, calibrate, eval): which recordings or
// synthetic towns (predictor/sample_source.h does the reading), the model, the split, the
// horizons and the threads.
#pragma once

#include <memory>
#include <set>
#include <string>

#include "args.h"
#include "catf/predictor/corpus.h"
#include "catf/predictor/sample_source.h"
#include "catf/predictor/predictor.h"

namespace catf::cli {

// --threads of the commands that run a network: libtorch's threads for the process (0: auto, see
// predictor::set_threads), the number set. UsageError outside 0..256, before libgomp would try.
int set_threads_flag(const Args& args);

// --tracks-format, --cache, --town-seed, --town-duration, --town-size, --towns,
// --town-vehicles, --stride, --types, --split-seed; switches --no-cache; --map and --tracks may
// repeat (kRecordingFlags), and so may --data.
inline const std::set<std::string> kDataFlags = {"--tracks-format", "--cache", "--town-seed",
                                                 "--town-duration", "--town-size", "--towns", "--town-vehicles",
                                                 "--stride", "--types", "--split-seed"};
inline const std::set<std::string> kDataSwitches = {"--no-cache", "--progress"};
inline const std::map<std::string, int> kRecordingFlags = {{"--data", 1}, {"--map", 1}, {"--tracks", 1}};

// The samples the flags name (predictor::SampleSource): --data and/or --map/--tracks pairs (same
// count of each), a predictor::Corpus; or neither: then --towns synthetic towns (default 1) from
// --town-seed (default 1). Features are of `spec`.
std::unique_ptr<predictor::SampleSource> load_data(const Args& args, const predictor::FeatureSpec& spec);

// The cache directory: --cache DIR, else predictor::default_cache_dir(); empty with --no-cache.
std::string cache_dir(const Args& args);

// A model file's path: NAME as a path when it names a file (or has a '/'), else the bundled
// model NAME (predictor::bundled_model_path).
std::string model_path(const std::string& name);
// --model MODEL|NAME|cv, or the default model.
predictor::Predictor load_model_flag(const Args& args);

// --split test|val|train|all (all: Split::None), `fallback` when absent.
dataset::Split split_flag(const Args& args, const std::string& fallback);

// --history S and --future S (seconds) as frames at the model's 10 Hz; `fallback` when absent.
int seconds_flag(const Args& args, const std::string& flag, int fallback, double dt);

}  // namespace catf::cli

