// The INTERACTION prediction benchmark's miss rate for catf eval on case files.
#pragma once

#include <string>

#include "catf/common/json.h"
#include "catf/feasibility/predictions.h"
#include "catf/predictor/features.h"
#include "data_flags.h"

namespace catf::cli {

// "benchmark_agents":N,"MR_1":..,"MR_3":..,"MR_6":.. for the samples that are benchmark cases (their
// recordings read again for the truth's yaw and speed at the last frame evaluated), written into
// the object open in `out`; nothing when there are none. `predictions` are those of `features`,
// in order.
void benchmark_json(json::Writer& out, const predictor::SampleSource& data, const predictor::Features& features,
                    const feasibility::Predictions& predictions);

}  // namespace catf::cli
