// l5kit's wide predictions CSV (write_pred_csv's layout) and the agents' positions its offsets
// are from.
#include "catf/common/file_io.h"
#include "csv_rows.h"

namespace catf::feasibility {
namespace internal {
namespace {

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

}  // namespace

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


}  // namespace internal

using namespace internal;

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

}  // namespace catf::feasibility
