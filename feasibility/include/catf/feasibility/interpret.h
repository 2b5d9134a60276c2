// The INTERACTION prediction benchmark's (INTERPRET challenge, dataset v1.2) names and
// submission format. A case is 4 s at 10 Hz, frames 1..40; frame 10 is the present and frames
// 11..40 are predicted. A submission, one CSV per scenario (<SCENARIO>_sub.csv), has the columns
// case_id,track_id,frame_id,timestamp_ms and x1,y1,...,x6,y6 per predicted frame, modality 1 the
// most confident; other columns are ignored, rows and columns in any order.
#pragma once

#include <string>
#include <string_view>

#include "catf/map/geometry.h"

namespace catf::feasibility {

inline constexpr long long kCasePresentFrame = 10;  // the present of a case: frames 1..10 observed
inline constexpr long long kCaseFrames = 40;
inline constexpr int kSubmissionModes = 6;          // modalities the benchmark scores

// "1.0" and "1" are the same case (the benchmark's example submission writes case ids as
// floats): an integral number is written as an integer, anything else is kept as it is.
std::string canonical_case_id(std::string_view id);
// The scenario a benchmark file is of: its file stem without the split or submission suffix
// (_train, _val, _obs, _test, _sub): DR_CHN_Merging_ZS0_val.csv and DR_CHN_Merging_ZS0_sub.csv
// are both DR_CHN_Merging_ZS0.
std::string benchmark_scenario(const std::string& path);
// The scene id catf gives a case, in recordings and predictions alike: SCENARIO_caseID.
std::string case_scene_id(const std::string& scenario, std::string_view case_id);
// The case id of such a scene id; empty when it is not one.
std::string case_of_scene(const std::string& scene_id);

// The benchmark's miss rate (MR, its single-agent track): a modality misses when its position
// at the last predicted frame is more than 1 m off the truth laterally or more than the
// longitudinal threshold off along it, both in the frame of the truth's yaw (psi_rad) there; the
// threshold is 1 m below 1.4 m/s, 2 m above 11 m/s and linear between, by the truth's speed
// there. A case misses when all its modalities do.
double benchmark_longitudinal_threshold(double speed);
bool benchmark_miss(const map::Point& predicted, const map::Point& truth, double truth_yaw, double truth_speed);

}  // namespace catf::feasibility
