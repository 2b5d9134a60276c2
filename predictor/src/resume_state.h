// The training state of a resume file (checkpoint.h's third section): where the run stopped, its
// best score, its schedule and every epoch's record. Written as one JSON object through
// json::Writer; read back from that, or from the key=value lines that files of runs before it
// hold ("epochs_done=3", "record epoch=1 loss=..."), so an interrupted run of an older catf resumes.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "catf/predictor/train.h"

namespace catf::predictor::internal {

struct RunState {
  int epochs_done = 0;
  std::int64_t step = 0;
  int best_epoch = 0;
  double best_score = std::numeric_limits<double>::infinity();  // no best yet
  double elapsed = 0.0;
  // The run's schedule, which a resumed run keeps (0 in files written before it was recorded).
  int batch = 0, warmup_epochs = -1;
  double learning_rate = 0.0;
  std::vector<EpochRecord> history;
};

// {"epochs_done":..,"step":..,"best_epoch":..,"best_score":..,"elapsed":..,"seed":..,"batch":..,
// "learning_rate":..,"warmup_epochs":..,"records":[{"epoch":..,"loss":..,"nll":..,"offroad":..,
// "lr":..,"sps":..,"seconds":..,"val_samples":..,"val_nll":..,"val_exact":..,"val_count":..,
// "ks":[..],"ade":[..],"fde":[..],"rate":[..]},..]}. A number that is not finite is null, and
// reads back as NaN (best_score's as +inf: no best yet).
std::string state_json(const RunState& state, std::uint64_t seed);

// Either form. Absent keys keep their defaults (files from before a key existed); a value that
// does not read (the file's checksum passed, so it was changed by hand) throws PredictorError
// naming `name` and the key; so does text that is no training state at all. `seed` (if given)
// receives the run's seed when the state records it.
RunState parse_state(const std::string& text, const std::string& name, std::uint64_t* seed);

}  // namespace catf::predictor::internal
