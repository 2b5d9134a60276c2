// Multi-modal trajectory predictions and ground truth, in memory and on disk.
//
// On disk (docs/cli.md, "Prediction files"):
//  - the long CSV `scene_id,agent_id,mode,confidence,step,x,y`, one row per waypoint, steps 1..H;
//  - l5kit's wide CSV as written by its write_pred_csv: `timestamp,track_id,conf_0..conf_{K-1},
//    coord_x{k}{t},coord_y{k}{t},...` whose coordinates are offsets from each agent's current
//    position (given separately) unless read as absolute;
//  - ground truth `scene_id,agent_id,step,x,y[,avail]`.
// Readers validate everything and throw catf::Error (FeasibilityError, or the common CSV reader's
// error) naming the file, the line and the field. Every reader takes gzip-compressed files.
// Writers write atomically (a temporary file beside the target, then rename).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "catf/feasibility/error.h"
#include "catf/map/geometry.h"

namespace catf::feasibility {

using map::Point;

// Long: scene_id,agent_id,mode,confidence,step,x,y. L5kit: l5kit's wide CSV. Interpret: the
// INTERACTION benchmark's submission CSV (interpret.h).
enum class PredictionFormat { Long, L5kit, Interpret };
const char* format_name(PredictionFormat format);  // "long", "l5kit", "interpret"

// One agent's K hypotheses of H steps. The waypoint of hypothesis k at step t (0-based here,
// step t+1 on disk) is Predictions::waypoints[offset + k * steps + t].
struct AgentPrediction {
  std::string scene_id;             // l5kit: the timestamp column
  std::string agent_id;             // l5kit: the track_id column
  std::size_t steps = 0;            // H
  std::size_t offset = 0;           // first waypoint in Predictions::waypoints
  std::vector<int> modes;           // each hypothesis' mode number as read (l5kit: k)
  std::vector<double> confidences;  // one per hypothesis, summing to 1
  Point origin;                     // the agent's current position, when known (l5kit relative)
  bool has_origin = false;
  std::size_t line = 0;             // the first line of the file naming this agent (for messages)

  std::size_t hypotheses() const { return confidences.size(); }
};

struct Predictions {
  PredictionFormat format = PredictionFormat::Long;
  std::string source;                  // the file read, for messages
  std::vector<AgentPrediction> agents;  // in the order they first appear in the file
  std::vector<Point> waypoints;        // every waypoint, map-frame metres, flat (see AgentPrediction)
  std::size_t l5kit_modes = 0;         // l5kit: conf_ columns of the file read; written back as many
  bool l5kit_absolute = false;         // l5kit: coordinates were read (and are written) as absolute
  // The confidences stand for an order only (a benchmark submission ranks its modalities and
  // says nothing more): the NLL is not defined for them.
  bool ranked_only = false;

  const Point* hypothesis(std::size_t agent, std::size_t k) const {
    const AgentPrediction& a = agents[agent];
    return waypoints.data() + a.offset + k * a.steps;
  }
  std::size_t hypothesis_count() const;
  std::size_t max_steps() const;
};

// A read-only run of T: a vector's contents or a caller's array, not owned.
template <class T>
class Span {
 public:
  Span() = default;
  Span(const T* data, std::size_t size) : data_(data), size_(size) {}
  Span(const std::vector<T>& v) : data_(v.data()), size_(v.size()) {}  // NOLINT: implicit on purpose
  const T* data() const { return data_; }
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  const T& operator[](std::size_t i) const { return data_[i]; }
  const T* begin() const { return data_; }
  const T* end() const { return data_ + size_; }

 private:
  const T* data_ = nullptr;
  std::size_t size_ = 0;
};

// Predictions read in place: those of a Predictions, or agents over a caller's waypoint array
// laid out as Predictions::waypoints (the Python bindings' numpy arrays), not copied. The
// functions that only read predictions take one; a Predictions converts to it implicitly.
struct PredictionsView {
  PredictionsView(const Predictions& p)  // NOLINT: implicit on purpose
      : agents(p.agents), waypoints(p.waypoints), source(p.source), ranked_only(p.ranked_only) {}
  PredictionsView(Span<AgentPrediction> a, Span<Point> w, std::string name)
      : agents(a), waypoints(w), source(std::move(name)) {}

  Span<AgentPrediction> agents;
  Span<Point> waypoints;
  std::string source;  // for messages
  bool ranked_only = false;  // Predictions::ranked_only

  const Point* hypothesis(std::size_t agent, std::size_t k) const {
    const AgentPrediction& a = agents[agent];
    return waypoints.data() + a.offset + k * a.steps;
  }
  std::size_t hypothesis_count() const;
  std::size_t max_steps() const;
};

// An agent's current position, for l5kit's relative coordinates.
struct AgentPosition {
  std::string scene_id;  // l5kit timestamp
  std::string agent_id;  // l5kit track_id
  Point position;
};

struct ReadOptions {
  // Accept confidences that do not sum to 1 within `tolerance` by dividing them by their sum
  // (which must be positive). Without it such an agent is an error.
  bool renormalize = false;
  double tolerance = 1e-6;
  // l5kit wide CSV: the coordinates are absolute map-frame positions, not offsets.
  bool absolute = false;
  // l5kit wide CSV with offsets: every agent's current position (see read_agent_positions).
  std::vector<AgentPosition> positions;
};

// The format of a predictions file, from its header. Throws FeasibilityError if it is neither.
// It reads the whole file (gzip too): to read a large file once, take read_predictions_text,
// then prediction_format and parse_predictions on the text.
PredictionFormat detect_prediction_format(const std::string& path);
// The same on text already in memory; `name` is used in messages.
PredictionFormat prediction_format(std::string_view text, const std::string& name);
// A predictions file's text, decompressed when it is gzip; catf::Error naming it past 2 GiB, for a
// directory or a missing file.
std::string read_predictions_text(const std::string& path);

// Reads any of the formats (chosen by the header). l5kit offsets need options.positions or
// options.absolute. Hypotheses keep the order of their mode numbers (long) or k (l5kit); an l5kit
// hypothesis with confidence 0 and every coordinate 0 is write_pred_csv's padding and is dropped.
// A benchmark submission: one agent per (case, track), scene case_scene_id(the file's
// scenario, the case), steps its frames in order (a run without gaps), modalities x1,y1.. (up
// to 6) its hypotheses with rank confidences (M - i) / (M (M + 1) / 2) for modality i + 1 of M,
// and ranked_only set.
Predictions read_predictions(const std::string& path, const ReadOptions& options = {});
// The same on text already in memory; `name` is used in messages.
// (Taken by value: a caller done with the text moves it in, and no copy is made.)
Predictions parse_predictions(std::string text, const std::string& name, const ReadOptions& options = {});

// CSV with a header naming `timestamp` (or `scene_id`), `track_id` (or `agent_id`), `x` and `y`;
// other columns are ignored. One row per agent.
std::vector<AgentPosition> read_agent_positions(const std::string& path);
std::vector<AgentPosition> parse_agent_positions(const std::string& text, const std::string& name);

// Writes in predictions.format, atomically. Interpret: agents of case scenes only, the 6 most
// confident hypotheses as x1,y1..x6,y6 in order of confidence, frames 11.. (timestamp_ms 100 a
// frame), agent_type car, track_to_predict 1. Long: modes as in AgentPrediction::modes. l5kit: as
// many conf_ columns as the file read had (or as the most hypotheses of any agent, if more), an
// agent with fewer hypotheses padded as write_pred_csv pads (confidence 0, coordinates 0);
// offsets are written as waypoint - origin unless l5kit_absolute. Numbers are written in the
// shortest form that reads back to the same double.
void write_predictions(const Predictions& predictions, const std::string& path);
std::string format_predictions(const Predictions& predictions);

// Ground truth: one future of H steps per agent, with per-step availability.
struct AgentTruth {
  std::string scene_id, agent_id;
  std::size_t steps = 0;   // H
  std::size_t offset = 0;  // first entry in GroundTruth::waypoints / avail
  std::size_t line = 0;
};

struct GroundTruth {
  std::string source;
  std::vector<AgentTruth> agents;
  std::vector<Point> waypoints;
  std::vector<std::uint8_t> avail;  // 1 available, 0 not (all 1 when the file has no avail column)
  bool has_avail = false;
};

// Ground truth read in place (see PredictionsView); a GroundTruth converts to it implicitly.
struct GroundTruthView {
  GroundTruthView(const GroundTruth& g)  // NOLINT: implicit on purpose
      : agents(g.agents), waypoints(g.waypoints), avail(g.avail), has_avail(g.has_avail), source(g.source) {}
  GroundTruthView(Span<AgentTruth> a, Span<Point> w, Span<std::uint8_t> av, bool given, std::string name)
      : agents(a), waypoints(w), avail(av), has_avail(given), source(std::move(name)) {}

  Span<AgentTruth> agents;
  Span<Point> waypoints;
  Span<std::uint8_t> avail;  // one per waypoint
  bool has_avail = false;
  std::string source;
};

// CSV with a header naming scene_id, agent_id, step, x, y and optionally avail (0 or 1); other
// columns are ignored. Each agent's steps run 1..H, once each.
GroundTruth read_ground_truth(const std::string& path);
GroundTruth parse_ground_truth(const std::string& text, const std::string& name);
// The first `steps` steps of every agent (those with fewer keep theirs): a shorter horizon.
Predictions first_steps(const Predictions& predictions, std::size_t steps);
GroundTruth first_steps(const GroundTruth& truth, std::size_t steps);

// Writes scene_id,agent_id,step,x,y,avail atomically (what read_ground_truth reads back).
void write_ground_truth(const GroundTruth& truth, const std::string& path);
std::string format_ground_truth(const GroundTruth& truth);

}  // namespace catf::feasibility
