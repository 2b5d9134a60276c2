// Predictions on disk: the format by the header, then its reader or writer (long_csv.cpp,
// l5kit_csv.cpp, interpret_io.cpp); ground truth in truth_csv.cpp.
#include "catf/common/file_io.h"
#include "catf/feasibility/predictions.h"
#include "csv_rows.h"
#include "interpret_io.h"

namespace catf::feasibility {

using namespace internal;

const char* format_name(PredictionFormat format) {
  switch (format) {
    case PredictionFormat::Long: return "long";
    case PredictionFormat::L5kit: return "l5kit";
    default: return "interpret";
  }
}

std::size_t PredictionsView::hypothesis_count() const {
  std::size_t n = 0;
  for (const AgentPrediction& a : agents) n += a.hypotheses();
  return n;
}

std::size_t PredictionsView::max_steps() const {
  std::size_t h = 0;
  for (const AgentPrediction& a : agents) h = std::max(h, a.steps);
  return h;
}

std::size_t Predictions::hypothesis_count() const { return PredictionsView(*this).hypothesis_count(); }
std::size_t Predictions::max_steps() const { return PredictionsView(*this).max_steps(); }

namespace {

enum class Kind { Long, L5kit, Interpret, Unknown };

Kind header_kind(const std::vector<std::string_view>& header) {
  if (column(header, "scene_id") != npos && column(header, "mode") != npos) return Kind::Long;
  if (column(header, "timestamp") != npos && column(header, "track_id") != npos && column(header, "conf_0") != npos)
    return Kind::L5kit;
  if (internal::is_submission_header(header)) return Kind::Interpret;
  return Kind::Unknown;
}

[[noreturn]] void unknown_header(const std::string& name) {
  fail(name, 1,
       std::string("header is neither the long format (") + kLongHeader +
           "), l5kit's wide format (timestamp,track_id,conf_0,...,coord_x00,coord_y00,...) nor an INTERACTION "
           "benchmark submission (case_id,track_id,frame_id,timestamp_ms,x1,y1,...)");
}

}  // namespace

std::string read_predictions_text(const std::string& path) {
  return read_file(path, text_input("predictions file", true));
}

PredictionFormat prediction_format(std::string_view text, const std::string& name) {
  // The header line only (the rows may be gigabytes), read as the parser reads it.
  CsvReader reader(std::string(text.substr(0, text.find('\n'))), name);
  std::vector<std::string_view> header;
  if (!reader.next(header)) fail(name, 1, text.empty() ? "empty file, expected a header" : "blank line, expected the header");
  const Kind kind = header_kind(header);
  if (kind == Kind::Unknown) unknown_header(name);
  return kind == Kind::Long ? PredictionFormat::Long : kind == Kind::L5kit ? PredictionFormat::L5kit : PredictionFormat::Interpret;
}

PredictionFormat detect_prediction_format(const std::string& path) {
  return prediction_format(read_predictions_text(path), path);
}

Predictions parse_predictions(std::string text, const std::string& name, const ReadOptions& options) {
  CsvReader reader(std::move(text), name);
  std::vector<std::string_view> header;
  if (!reader.next(header)) fail(name, 1, "empty file, expected a header");
  if (reader.line() != 1) fail(name, reader.line(), "the header must be the first line");
  std::vector<std::string_view> names = header;  // views stay valid: the reader keeps its text
  switch (header_kind(names)) {
    case Kind::Long: return parse_long(reader, names, options);
    case Kind::L5kit: return parse_l5kit(reader, names, options);
    case Kind::Interpret: return internal::parse_submission(reader, names);
    default: unknown_header(name);
  }
}

Predictions read_predictions(const std::string& path, const ReadOptions& options) {
  return parse_predictions(read_predictions_text(path), path, options);
}

std::string format_predictions(const Predictions& p) {
  switch (p.format) {
    case PredictionFormat::Long: return format_long(p);
    case PredictionFormat::L5kit: return format_l5kit(p);
    default: return internal::format_submission(p);
  }
}

Predictions first_steps(const Predictions& p, std::size_t steps) {
  Predictions out = p;
  out.waypoints.clear();
  for (std::size_t a = 0; a < p.agents.size(); ++a) {
    AgentPrediction& agent = out.agents[a];
    const std::size_t keep = std::min(agent.steps, steps);
    agent.offset = out.waypoints.size();
    for (std::size_t k = 0; k < agent.hypotheses(); ++k) {
      const Point* w = p.hypothesis(a, k);
      out.waypoints.insert(out.waypoints.end(), w, w + keep);
    }
    agent.steps = keep;
  }
  return out;
}

void write_predictions(const Predictions& predictions, const std::string& path) {
  catf::write_file_atomically(path, format_predictions(predictions));
}

}  // namespace catf::feasibility
