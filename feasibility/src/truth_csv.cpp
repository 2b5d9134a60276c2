// Ground truth CSV: scene_id,agent_id,step,x,y[,avail].
#include "catf/common/file_io.h"
#include "csv_rows.h"

namespace catf::feasibility {

using namespace internal;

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

}  // namespace catf::feasibility
