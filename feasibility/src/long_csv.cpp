// The long predictions CSV: scene_id,agent_id,mode,confidence,step,x,y, one row per waypoint.
#include "csv_rows.h"

namespace catf::feasibility::internal {
namespace {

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

}  // namespace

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

}  // namespace catf::feasibility::internal
