// The INTERPRET submission format inside the predictions readers and writers (predictions_io.cpp).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "catf/common/csv.h"
#include "catf/feasibility/predictions.h"

namespace catf::feasibility::internal {

// Has the header case_id, track_id, frame_id, x1 and y1?
bool is_submission_header(const std::vector<std::string_view>& header);
// Every row after the header; one agent per (case, track), modalities as hypotheses ranked by
// their index, confidences by rank (see read_predictions).
Predictions parse_submission(csv::CsvReader& reader, const std::vector<std::string_view>& header);
// The agents of case scenes (case_scene_id) as a submission: the K <= 6 most confident
// hypotheses as x1,y1.., frames 11.. (throws FeasibilityError for any other scene).
std::string format_submission(const Predictions& predictions);

}  // namespace catf::feasibility::internal
