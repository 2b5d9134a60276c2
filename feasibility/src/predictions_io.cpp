// Readers and writers of predictions (long and l5kit wide CSV), agent positions and ground truth.
#include <algorithm>
#include <atomic>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <unistd.h>
#include <unordered_map>

#include "catf/feasibility/predictions.h"
#include "catf/common/csv.h"
#include "catf/common/file_io.h"
#include "interpret_io.h"

namespace catf::feasibility {

// Text inputs above this size (decompressed) are refused (docs/reliability.md, "Limits").

using csv::append_field;
using csv::append_number;
using csv::column;
using csv::CsvReader;
using csv::fail;
using csv::finite_field;
using csv::integer_field;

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

constexpr std::size_t npos = std::string::npos;
const char* const kLongHeader = "scene_id,agent_id,mode,confidence,step,x,y";

std::string agent_key(std::string_view scene, std::string_view agent) {
  std::string key;
  key.reserve(scene.size() + agent.size() + 1);
  key.append(scene);
  key.push_back('\x1f');
  key.append(agent);
  return key;
}

std::string who(const std::string& scene, const std::string& agent, const char* scene_name = "scene",
                const char* agent_name = "agent") {
  return std::string(scene_name) + " '" + scene + "' " + agent_name + " '" + agent + "'";
}

std::string number_text(double v) {
  std::string s;
  append_number(s, v);
  return s;
}

// Finds every named column or fails naming the first missing one.
std::vector<std::size_t> require_columns(const std::vector<std::string_view>& header,
                                         const std::vector<const char*>& names, const std::string& file,
                                         const std::string& expected) {
  std::vector<std::size_t> at;
  for (const char* n : names) {
    const std::size_t c = column(header, n);
    if (c == npos) fail(file, 1, std::string("header lacks column '") + n + "' (expected " + expected + ")");
    at.push_back(c);
  }
  return at;
}

void check_field_count(const CsvReader& r, const std::vector<std::string_view>& fields, std::size_t expected) {
  if (fields.size() != expected)
    fail(r.name(), r.line(), "expected " + std::to_string(expected) + " fields as in the header, got " +
                                 std::to_string(fields.size()));
}

void check_confidences(const std::string& file, AgentPrediction& a, const ReadOptions& options,
                       const std::string& field, const std::string& subject) {
  double sum = 0.0;
  for (double c : a.confidences) sum += c;
  if (std::fabs(sum - 1.0) <= options.tolerance) return;
  if (!options.renormalize)
    fail(file, a.line, field,
         "the confidences of " + subject + " sum to " + number_text(sum) +
             ", not 1 (within 1e-6); --renormalize divides them by their sum");
  if (!(sum > 0.0)) fail(file, a.line, field, "cannot renormalize: the confidences of " + subject + " sum to 0");
  for (double& c : a.confidences) c /= sum;
}

// Formats with one row per agent (l5kit's wide CSV, the agents' positions): fails where an agent
// was given on an earlier line. subject() names it; it is only built on failure.
template <class Name>
void check_first_row(std::unordered_map<std::string, std::size_t>& seen, const std::string& key, const CsvReader& reader,
                     const std::string& field, const Name& subject) {
  if (auto [it, fresh] = seen.try_emplace(key, reader.line()); !fresh)
    fail(reader.name(), reader.line(), field,
         "duplicate agent: " + subject() + " is already given at line " + std::to_string(it->second));
}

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

// ---- shared by the long format and the ground truth -----------------------------------------

// Numbers the (scene, agent) pairs of a file's rows in order of first appearance; a new pair
// appends an agent (scene_id, agent_id and the line it is first seen at).
template <class Agent>
class AgentTable {
 public:
  explicit AgentTable(std::vector<Agent>& agents) : agents_(agents) {}

  std::uint32_t index(std::string_view scene, std::string_view agent, const CsvReader& reader) {
    key_ = agent_key(scene, agent);
    auto [it, fresh] = ids_.try_emplace(key_, static_cast<std::uint32_t>(agents_.size()));
    if (fresh) {
      if (agents_.size() >= UINT32_MAX) fail(reader.name(), reader.line(), "too many agents");
      Agent a;
      a.scene_id = std::string(scene);
      a.agent_id = std::string(agent);
      a.line = reader.line();
      agents_.push_back(std::move(a));
    }
    return it->second;
  }

 private:
  std::vector<Agent>& agents_;
  std::unordered_map<std::string, std::uint32_t> ids_;
  std::string key_;
};

// Rows grouped by agent (a counting sort, so file order is kept within an agent): agent a's rows
// are rows[start[a], start[a + 1]).
template <class Row>
struct RowsByAgent {
  std::vector<Row> rows;
  std::vector<std::size_t> start;
};

template <class Row>
RowsByAgent<Row> group_by_agent(std::vector<Row>& rows, std::size_t agents) {
  RowsByAgent<Row> g;
  g.start.assign(agents + 1, 0);
  for (const Row& r : rows) ++g.start[r.agent + 1];
  for (std::size_t a = 0; a < agents; ++a) g.start[a + 1] += g.start[a];
  g.rows.resize(rows.size());
  std::vector<std::size_t> fill(g.start.begin(), g.start.end() - 1);
  for (const Row& r : rows) g.rows[fill[r.agent]++] = r;
  rows.clear();
  rows.shrink_to_fit();
  return g;
}

// Row r of a series sorted by step that begins at first must be step (r - first) + 1: steps run
// 1..H, once each. series() names the series (an agent's mode, an agent) in the error; it is only
// built on failure.
template <class Row, class Name>
void check_step(const std::string& file, const Row* first, const Row* r, const Name& series) {
  const std::size_t expected = static_cast<std::size_t>(r - first) + 1;
  if (r != first && r->step == (r - 1)->step)
    fail(file, r->line, "step",
         "duplicate row: " + series() + " step " + std::to_string(r->step) + " is already given at line " +
             std::to_string((r - 1)->line));
  if (static_cast<std::size_t>(r->step) != expected)
    fail(file, r->line, "step", series() + " has no step " + std::to_string(expected) + " (steps run 1..H, once each)");
}

// ---- long format ----------------------------------------------------------------------------

struct LongRow {
  std::uint32_t agent;
  std::int32_t mode;
  std::int32_t step;
  double confidence, x, y;
  std::size_t line;
};

// Every row after the header, in file order; the agents are appended as they first appear.
std::vector<LongRow> read_long_rows(CsvReader& reader, const std::vector<std::string_view>& header,
                                    std::vector<AgentPrediction>& agents) {
  const std::string& name = reader.name();
  const std::vector<std::size_t> at = require_columns(
      header, {"scene_id", "agent_id", "mode", "confidence", "step", "x", "y"}, name, kLongHeader);
  const std::size_t ncols = header.size();
  AgentTable<AgentPrediction> table(agents);
  std::vector<LongRow> rows;
  std::vector<std::string_view> f;
  while (reader.next(f)) {
    check_field_count(reader, f, ncols);
    LongRow row;
    row.agent = table.index(f[at[0]], f[at[1]], reader);
    row.mode = static_cast<std::int32_t>(integer_field(reader, f[at[2]], "mode", 0, INT32_MAX));
    row.confidence = finite_field(reader, f[at[3]], "confidence");
    if (row.confidence < 0.0) fail(name, reader.line(), "confidence", "'" + std::string(f[at[3]]) + "' is negative");
    row.step = static_cast<std::int32_t>(integer_field(reader, f[at[4]], "step", 1, INT32_MAX));
    row.x = finite_field(reader, f[at[5]], "x");
    row.y = finite_field(reader, f[at[6]], "y");
    row.line = reader.line();
    rows.push_back(row);
  }
  return rows;
}

// One mode's rows [first, last), sorted by step: steps 1..H, each with the mode's confidence.
void add_long_mode(const std::string& name, const std::string& subject, const LongRow* first, const LongRow* last,
                   std::vector<Point>& waypoints) {
  for (const LongRow* r = first; r != last; ++r) {
    check_step(name, first, r, [&] { return subject + " mode " + std::to_string(r->mode); });
    if (r->confidence != first->confidence)
      fail(name, r->line, "confidence",
           number_text(r->confidence) + " differs from " + number_text(first->confidence) + " given for " + subject +
               " mode " + std::to_string(r->mode) + " at line " + std::to_string(first->line));
    waypoints.push_back({r->x, r->y});
  }
}

// One agent's rows [first, last), sorted by mode and step: its hypotheses, one H for all of them.
void add_long_agent(const std::string& name, AgentPrediction& agent, const LongRow* first, const LongRow* last,
                    const ReadOptions& options, std::vector<Point>& waypoints) {
  const std::string subject = who(agent.scene_id, agent.agent_id);
  agent.offset = waypoints.size();
  std::size_t steps = 0, steps_line = 0;
  int steps_mode = 0;
  for (const LongRow* g = first; g != last;) {
    const LongRow* end = g;
    while (end != last && end->mode == g->mode) ++end;
    add_long_mode(name, subject, g, end, waypoints);
    const std::size_t h = static_cast<std::size_t>(end - g);
    if (agent.modes.empty()) {
      steps = h;
      steps_line = g->line;
      steps_mode = g->mode;
    } else if (h != steps) {
      fail(name, (end - 1)->line, "step",
           subject + " mode " + std::to_string(g->mode) + " has " + std::to_string(h) + " steps but mode " +
               std::to_string(steps_mode) + " (line " + std::to_string(steps_line) + ") has " +
               std::to_string(steps) + " (one H per agent)");
    }
    agent.modes.push_back(g->mode);
    agent.confidences.push_back(g->confidence);
    g = end;
  }
  agent.steps = steps;
  check_confidences(name, agent, options, "confidence", subject);
}

Predictions parse_long(CsvReader& reader, const std::vector<std::string_view>& header, const ReadOptions& options) {
  const std::string& name = reader.name();
  Predictions p;
  p.format = PredictionFormat::Long;
  p.source = name;
  std::vector<LongRow> rows = read_long_rows(reader, header, p.agents);
  if (rows.empty()) fail(name, 1, "no predictions after the header");
  // Group the rows by agent, then sort each agent's by mode, step.
  RowsByAgent<LongRow> grouped = group_by_agent(rows, p.agents.size());
  p.waypoints.reserve(grouped.rows.size());
  for (std::size_t a = 0; a < p.agents.size(); ++a) {
    LongRow* first = grouped.rows.data() + grouped.start[a];
    LongRow* last = grouped.rows.data() + grouped.start[a + 1];
    std::stable_sort(first, last, [](const LongRow& u, const LongRow& v) {
      return u.mode != v.mode ? u.mode < v.mode : u.step < v.step;
    });
    add_long_agent(name, p.agents[a], first, last, options, p.waypoints);
  }
  return p;
}

// ---- l5kit wide format ----------------------------------------------------------------------

std::string coord_name(char axis, std::size_t k, std::size_t t) {
  return std::string("coord_") + axis + std::to_string(k) + std::to_string(t);
}

// Where each value of a wide row is: K modes of H steps; x and y of mode k, step t at k * H + t.
struct L5kitColumns {
  std::size_t timestamp = npos, track_id = npos;
  std::size_t modes = 0, steps = 0;
  std::vector<std::size_t> conf, x, y;
  std::vector<std::string> conf_name;
};

// K from conf_0..conf_{K-1}, H from the number of coord_x columns; each checked.
void count_modes_and_steps(const std::vector<std::string_view>& header, const std::string& name, L5kitColumns& c) {
  while (column(header, "conf_" + std::to_string(c.modes)) != npos) ++c.modes;
  std::size_t conf_columns = 0, x_columns = 0;
  for (std::string_view h : header) {
    if (h.substr(0, 5) == "conf_") ++conf_columns;
    if (h.substr(0, 7) == "coord_x") ++x_columns;
  }
  if (conf_columns != c.modes)
    fail(name, 1, "conf_ columns must be conf_0..conf_{K-1}; found " + std::to_string(conf_columns) +
                      " conf_ columns but only conf_0..conf_" + std::to_string(c.modes - 1));
  if (c.modes > 10)
    fail(name, 1, std::to_string(c.modes) + " modes: l5kit's column names coord_x{k}{t} are ambiguous beyond 10 modes");
  if (x_columns == 0 || x_columns % c.modes != 0)
    fail(name, 1, std::to_string(x_columns) + " coord_x columns for " + std::to_string(c.modes) +
                      " modes: expected K x H of them");
  c.steps = x_columns / c.modes;
}

L5kitColumns l5kit_columns(const std::vector<std::string_view>& header, const std::string& name) {
  L5kitColumns c;
  c.timestamp = column(header, "timestamp");
  c.track_id = column(header, "track_id");
  count_modes_and_steps(header, name, c);
  const std::size_t modes = c.modes, steps = c.steps;
  c.x.resize(modes * steps);
  c.y.resize(modes * steps);
  for (std::size_t k = 0; k < modes; ++k)
    for (std::size_t t = 0; t < steps; ++t) {
      c.x[k * steps + t] = column(header, coord_name('x', k, t));
      c.y[k * steps + t] = column(header, coord_name('y', k, t));
      if (c.x[k * steps + t] == npos) fail(name, 1, "header lacks column '" + coord_name('x', k, t) + "'");
      if (c.y[k * steps + t] == npos) fail(name, 1, "header lacks column '" + coord_name('y', k, t) + "'");
    }
  for (std::size_t k = 0; k < modes; ++k) {
    c.conf_name.push_back("conf_" + std::to_string(k));
    c.conf.push_back(column(header, c.conf_name[k]));
  }
  return c;
}

// The agents' positions by agent key; required unless the coordinates are absolute.
std::unordered_map<std::string, Point> positions_by_agent(const ReadOptions& options, const std::string& name) {
  std::unordered_map<std::string, Point> positions;
  if (options.absolute) return positions;
  if (options.positions.empty())
    throw FeasibilityError(name +
                           ": l5kit coordinates are offsets from each agent's current position: give the agents' "
                           "positions (--agents FILE) or read the coordinates as absolute (--absolute)");
  positions.reserve(options.positions.size());
  for (const AgentPosition& a : options.positions) positions[agent_key(a.scene_id, a.agent_id)] = a.position;
  return positions;
}

// A row's confidences (finite, not negative) and coordinates (finite).
void read_l5kit_values(const CsvReader& reader, const std::vector<std::string_view>& f, const L5kitColumns& c,
                       std::vector<double>& conf, std::vector<Point>& coords) {
  for (std::size_t k = 0; k < c.modes; ++k) {
    conf[k] = finite_field(reader, f[c.conf[k]], c.conf_name[k]);
    if (conf[k] < 0.0) fail(reader.name(), reader.line(), c.conf_name[k], "'" + std::string(f[c.conf[k]]) + "' is negative");
  }
  for (std::size_t i = 0; i < c.modes * c.steps; ++i) {
    coords[i].x = finite_field(reader, f[c.x[i]], coord_name('x', i / c.steps, i % c.steps));
    coords[i].y = finite_field(reader, f[c.y[i]], coord_name('y', i / c.steps, i % c.steps));
  }
}

// Appends agent a with its hypotheses. Confidences are checked over all modes; then
// write_pred_csv's padding (confidence 0, every coordinate 0) is dropped.
void add_l5kit_agent(Predictions& p, AgentPrediction a, const std::vector<double>& conf, const std::vector<Point>& coords,
                     std::size_t steps, const ReadOptions& options, const std::string& subject) {
  a.confidences = conf;
  check_confidences(p.source, a, options, "conf_0", subject);
  const std::vector<double> checked = a.confidences;
  a.confidences.clear();
  a.steps = steps;
  a.offset = p.waypoints.size();
  for (std::size_t k = 0; k < conf.size(); ++k) {
    bool zero = checked[k] == 0.0;
    for (std::size_t t = 0; zero && t < steps; ++t) zero = coords[k * steps + t].x == 0.0 && coords[k * steps + t].y == 0.0;
    if (zero) continue;
    a.modes.push_back(static_cast<int>(k));
    a.confidences.push_back(checked[k]);
    for (std::size_t t = 0; t < steps; ++t) {
      const Point& c = coords[k * steps + t];
      p.waypoints.push_back(a.has_origin ? Point{a.origin.x + c.x, a.origin.y + c.y} : c);
    }
  }
  p.agents.push_back(std::move(a));
}

Predictions parse_l5kit(CsvReader& reader, const std::vector<std::string_view>& header, const ReadOptions& options) {
  const std::string& name = reader.name();
  const L5kitColumns c = l5kit_columns(header, name);
  const std::unordered_map<std::string, Point> positions = positions_by_agent(options, name);
  Predictions p;
  p.format = PredictionFormat::L5kit;
  p.source = name;
  p.l5kit_modes = c.modes;
  p.l5kit_absolute = options.absolute;
  std::unordered_map<std::string, std::size_t> seen;
  std::vector<std::string_view> f;
  std::vector<double> conf(c.modes);
  std::vector<Point> coords(c.modes * c.steps);
  while (reader.next(f)) {
    check_field_count(reader, f, header.size());
    AgentPrediction a;
    a.scene_id = std::string(f[c.timestamp]);
    a.agent_id = std::string(f[c.track_id]);
    a.line = reader.line();
    const std::string key = agent_key(a.scene_id, a.agent_id);
    const std::string subject = who(a.scene_id, a.agent_id, "timestamp", "track_id");
    check_first_row(seen, key, reader, "track_id", [&] { return subject; });
    read_l5kit_values(reader, f, c, conf, coords);
    if (!options.absolute) {
      auto it = positions.find(key);
      if (it == positions.end())
        fail(name, reader.line(), "track_id", "no position for " + subject + " among the agents' positions");
      a.origin = it->second;
      a.has_origin = true;
    }
    add_l5kit_agent(p, std::move(a), conf, coords, c.steps, options, subject);
  }
  if (p.agents.empty()) fail(name, 1, "no predictions after the header");
  return p;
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

// ---- agent positions ------------------------------------------------------------------------

std::vector<AgentPosition> parse_agent_positions(const std::string& text, const std::string& name) {
  CsvReader reader(text, name);
  std::vector<std::string_view> header;
  if (!reader.next(header)) fail(name, 1, "empty file, expected a header timestamp,track_id,x,y");
  std::size_t sc = column(header, "timestamp"), ag = column(header, "track_id");
  if (sc == npos) sc = column(header, "scene_id");
  if (ag == npos) ag = column(header, "agent_id");
  const std::size_t xc = column(header, "x"), yc = column(header, "y");
  if (sc == npos || ag == npos || xc == npos || yc == npos)
    fail(name, 1, "header must name columns timestamp (or scene_id), track_id (or agent_id), x and y");
  std::vector<AgentPosition> out;
  std::unordered_map<std::string, std::size_t> seen;
  std::vector<std::string_view> f;
  while (reader.next(f)) {
    check_field_count(reader, f, header.size());
    AgentPosition a;
    a.scene_id = std::string(f[sc]);
    a.agent_id = std::string(f[ag]);
    check_first_row(seen, agent_key(a.scene_id, a.agent_id), reader, std::string(header[ag]),
                    [&] { return who(a.scene_id, a.agent_id, "timestamp", "track_id"); });
    a.position.x = finite_field(reader, f[xc], "x");
    a.position.y = finite_field(reader, f[yc], "y");
    out.push_back(std::move(a));
  }
  return out;
}

std::vector<AgentPosition> read_agent_positions(const std::string& path) {
  return parse_agent_positions(read_file(path, text_input("agents file", true)), path);
}

// ---- ground truth ---------------------------------------------------------------------------

namespace {

struct TruthRow {
  std::uint32_t agent;
  std::int32_t step;
  double x, y;
  std::uint8_t avail;
  std::size_t line;
};

// Every row after the header, in file order; the agents are appended as they first appear.
std::vector<TruthRow> read_truth_rows(CsvReader& reader, const std::vector<std::string_view>& header, GroundTruth& gt) {
  const std::string& name = reader.name();
  const std::vector<std::size_t> at =
      require_columns(header, {"scene_id", "agent_id", "step", "x", "y"}, name, "scene_id,agent_id,step,x,y[,avail]");
  const std::size_t av = column(header, "avail");
  gt.has_avail = av != npos;
  AgentTable<AgentTruth> table(gt.agents);
  std::vector<TruthRow> rows;
  std::vector<std::string_view> f;
  while (reader.next(f)) {
    check_field_count(reader, f, header.size());
    TruthRow r;
    r.agent = table.index(f[at[0]], f[at[1]], reader);
    r.step = static_cast<std::int32_t>(integer_field(reader, f[at[2]], "step", 1, INT32_MAX));
    r.x = finite_field(reader, f[at[3]], "x");
    r.y = finite_field(reader, f[at[4]], "y");
    r.avail = 1;
    if (gt.has_avail) {
      const double v = finite_field(reader, f[av], "avail");
      if (v != 0.0 && v != 1.0) fail(name, reader.line(), "avail", "'" + std::string(f[av]) + "' is not 0 or 1");
      r.avail = v == 1.0;
    }
    r.line = reader.line();
    rows.push_back(r);
  }
  return rows;
}

// One agent's rows [first, last), sorted by step: steps 1..H.
void add_truth_agent(const std::string& name, AgentTruth& a, const TruthRow* first, const TruthRow* last, GroundTruth& gt) {
  a.offset = gt.waypoints.size();
  for (const TruthRow* r = first; r != last; ++r) {
    check_step(name, first, r, [&] { return who(a.scene_id, a.agent_id); });
    gt.waypoints.push_back({r->x, r->y});
    gt.avail.push_back(r->avail);
  }
  a.steps = static_cast<std::size_t>(last - first);
}

GroundTruth parse_ground_truth_text(std::string text, const std::string& name) {
  CsvReader reader(std::move(text), name);
  std::vector<std::string_view> header;
  if (!reader.next(header)) fail(name, 1, "empty file, expected a header scene_id,agent_id,step,x,y[,avail]");
  GroundTruth gt;
  gt.source = name;
  std::vector<TruthRow> rows = read_truth_rows(reader, header, gt);
  if (rows.empty()) fail(name, 1, "no ground truth after the header");
  RowsByAgent<TruthRow> grouped = group_by_agent(rows, gt.agents.size());
  gt.waypoints.reserve(grouped.rows.size());
  gt.avail.reserve(grouped.rows.size());
  for (std::size_t a = 0; a < gt.agents.size(); ++a) {
    TruthRow* first = grouped.rows.data() + grouped.start[a];
    TruthRow* last = grouped.rows.data() + grouped.start[a + 1];
    std::stable_sort(first, last, [](const TruthRow& u, const TruthRow& v) { return u.step < v.step; });
    add_truth_agent(name, gt.agents[a], first, last, gt);
  }
  return gt;
}

}  // namespace

GroundTruth parse_ground_truth(const std::string& text, const std::string& name) {
  return parse_ground_truth_text(text, name);
}

GroundTruth read_ground_truth(const std::string& path) {
  return parse_ground_truth_text(read_file(path, text_input("ground truth file", true)), path);
}

// ---- writers --------------------------------------------------------------------------------

namespace {

// The long format: one row per waypoint.
std::string format_long(const Predictions& p) {
  std::string out;
  out.reserve(p.waypoints.size() * 48 + 64);
  out += kLongHeader;
  out += '\n';
  std::string prefix;
  for (const AgentPrediction& a : p.agents) {
    for (std::size_t k = 0; k < a.hypotheses(); ++k) {
      prefix.clear();
      append_field(prefix, a.scene_id);
      prefix += ',';
      append_field(prefix, a.agent_id);
      prefix += ',';
      prefix += std::to_string(a.modes.size() > k ? a.modes[k] : static_cast<int>(k));
      prefix += ',';
      append_number(prefix, a.confidences[k]);
      prefix += ',';
      const Point* w = p.waypoints.data() + a.offset + k * a.steps;
      for (std::size_t t = 0; t < a.steps; ++t) {
        out += prefix;
        out += std::to_string(t + 1);
        out += ',';
        append_number(out, w[t].x);
        out += ',';
        append_number(out, w[t].y);
        out += '\n';
      }
    }
  }
  return out;
}

// The K and H of every row of l5kit's wide format, checking that the agents fit it.
std::pair<std::size_t, std::size_t> l5kit_shape(const Predictions& p) {
  std::size_t modes = p.l5kit_modes, steps = 0;
  for (const AgentPrediction& a : p.agents) {
    modes = std::max(modes, a.hypotheses());
    if (steps == 0) steps = a.steps;
    if (a.steps != steps)
      throw FeasibilityError("cannot write l5kit's wide format: " + who(a.scene_id, a.agent_id, "timestamp", "track_id") +
                             " has " + std::to_string(a.steps) + " steps, others " + std::to_string(steps));
    if (!p.l5kit_absolute && !a.has_origin)
      throw FeasibilityError("cannot write l5kit offsets: no position for " +
                             who(a.scene_id, a.agent_id, "timestamp", "track_id"));
  }
  if (modes > 10) throw FeasibilityError("cannot write l5kit's wide format with more than 10 modes");
  if (modes == 0) modes = 1;
  return {modes, steps};
}

// One agent's row, padded to `modes` hypotheses with confidence 0 and zero coordinates.
void append_l5kit_row(std::string& out, const Predictions& p, const AgentPrediction& a, std::size_t modes,
                      std::size_t steps) {
  append_field(out, a.scene_id);
  out += ',';
  append_field(out, a.agent_id);
  for (std::size_t k = 0; k < modes; ++k) {
    out += ',';
    append_number(out, k < a.hypotheses() ? a.confidences[k] : 0.0);
  }
  for (std::size_t k = 0; k < modes; ++k) {
    const Point* w = k < a.hypotheses() ? p.waypoints.data() + a.offset + k * a.steps : nullptr;
    for (std::size_t t = 0; t < steps; ++t) {
      double x = 0.0, y = 0.0;
      if (w) {
        x = w[t].x;
        y = w[t].y;
        if (!p.l5kit_absolute) {
          x -= a.origin.x;
          y -= a.origin.y;
        }
      }
      out += ',';
      append_number(out, x);
      out += ',';
      append_number(out, y);
    }
  }
  out += '\n';
}

// l5kit wide: one row per agent, every agent with the same H and K columns.
std::string format_l5kit(const Predictions& p) {
  const auto [modes, steps] = l5kit_shape(p);
  std::string out;
  out.reserve(p.agents.size() * (modes * steps * 2 * 12 + 64) + 64);
  out += "timestamp,track_id";
  for (std::size_t k = 0; k < modes; ++k) out += ",conf_" + std::to_string(k);
  for (std::size_t k = 0; k < modes; ++k)
    for (std::size_t t = 0; t < steps; ++t) out += "," + coord_name('x', k, t) + "," + coord_name('y', k, t);
  out += '\n';
  for (const AgentPrediction& a : p.agents) append_l5kit_row(out, p, a, modes, steps);
  return out;
}

}  // namespace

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

GroundTruth first_steps(const GroundTruth& g, std::size_t steps) {
  GroundTruth out = g;
  out.waypoints.clear();
  out.avail.clear();
  for (std::size_t a = 0; a < g.agents.size(); ++a) {
    AgentTruth& agent = out.agents[a];
    const std::size_t keep = std::min(agent.steps, steps), from = g.agents[a].offset;
    agent.offset = out.waypoints.size();
    out.waypoints.insert(out.waypoints.end(), g.waypoints.begin() + static_cast<std::ptrdiff_t>(from),
                         g.waypoints.begin() + static_cast<std::ptrdiff_t>(from + keep));
    out.avail.insert(out.avail.end(), g.avail.begin() + static_cast<std::ptrdiff_t>(from),
                     g.avail.begin() + static_cast<std::ptrdiff_t>(from + keep));
    agent.steps = keep;
  }
  return out;
}

std::string format_ground_truth(const GroundTruth& g) {
  std::string out = "scene_id,agent_id,step,x,y,avail\n";
  std::string prefix;
  for (const AgentTruth& a : g.agents) {
    prefix.clear();
    append_field(prefix, a.scene_id);
    prefix += ',';
    append_field(prefix, a.agent_id);
    prefix += ',';
    for (std::size_t t = 0; t < a.steps; ++t) {
      const Point& w = g.waypoints[a.offset + t];
      out += prefix;
      out += std::to_string(t + 1);
      out += ',';
      append_number(out, w.x);
      out += ',';
      append_number(out, w.y);
      out += g.avail.empty() || g.avail[a.offset + t] ? ",1\n" : ",0\n";
    }
  }
  return out;
}

void write_ground_truth(const GroundTruth& truth, const std::string& path) {
  catf::write_file_atomically(path, format_ground_truth(truth));
}

void write_predictions(const Predictions& predictions, const std::string& path) {
  catf::write_file_atomically(path, format_predictions(predictions));
}

}  // namespace catf::feasibility
