// The INTERACTION prediction benchmark's names and its submission CSV (interpret.h).
#include "interpret_io.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <numeric>

#include "catf/feasibility/interpret.h"

namespace catf::feasibility {

namespace internal {
namespace {

using csv::column;
using csv::fail;
constexpr std::size_t npos = std::string::npos;

struct Columns {
  std::size_t case_id, track, frame;
  std::vector<std::size_t> x, y;  // modality i at x[i], y[i]
};

Columns columns_of(const std::vector<std::string_view>& h) {
  Columns c{column(h, "case_id"), column(h, "track_id"), column(h, "frame_id"), {}, {}};
  for (int m = 1; m <= kSubmissionModes; ++m) {
    const std::size_t x = column(h, "x" + std::to_string(m)), y = column(h, "y" + std::to_string(m));
    if (x == npos || y == npos) break;
    c.x.push_back(x), c.y.push_back(y);
  }
  return c;
}

struct Row {
  long long frame;
  std::size_t line;
  std::vector<Point> xy;  // one per modality
};

// Rank confidences: modality i of M gets (M - i) / (M (M + 1) / 2), i from 0.
std::vector<double> rank_confidences(std::size_t m) {
  std::vector<double> c(m);
  const double total = static_cast<double>(m * (m + 1)) / 2.0;
  for (std::size_t i = 0; i < m; ++i) c[i] = static_cast<double>(m - i) / total;
  return c;
}

}  // namespace

bool is_submission_header(const std::vector<std::string_view>& h) {
  for (const char* n : {"case_id", "track_id", "frame_id", "x1", "y1"})
    if (column(h, n) == npos) return false;
  return true;
}

Predictions parse_submission(csv::CsvReader& reader, const std::vector<std::string_view>& header) {
  const std::string& name = reader.name();
  const Columns c = columns_of(header);
  const std::string scenario = benchmark_scenario(name);
  // (case, track) in order of first appearance, each with its rows.
  std::map<std::pair<std::string, std::string>, std::size_t> index;
  std::vector<std::pair<std::string, std::string>> keys;
  std::vector<std::vector<Row>> rows;
  std::vector<std::string_view> f;
  while (reader.next(f)) {
    if (f.size() != header.size())
      fail(name, reader.line(), "expected " + std::to_string(header.size()) + " fields as in the header, got " +
                                    std::to_string(f.size()));
    std::pair<std::string, std::string> key{canonical_case_id(f[c.case_id]), std::string(f[c.track])};
    if (key.first.empty() || key.second.empty()) fail(name, reader.line(), "empty case_id or track_id");
    auto [it, added] = index.emplace(key, keys.size());
    if (added) keys.push_back(key), rows.emplace_back();
    Row r{csv::integer_field(reader, f[c.frame], "frame_id", -(1LL << 40), 1LL << 40), reader.line(), {}};
    for (std::size_t m = 0; m < c.x.size(); ++m)
      r.xy.push_back({csv::finite_field(reader, f[c.x[m]], "x" + std::to_string(m + 1)),
                      csv::finite_field(reader, f[c.y[m]], "y" + std::to_string(m + 1))});
    rows[it->second].push_back(std::move(r));
  }
  Predictions p;
  p.format = PredictionFormat::Interpret;
  p.source = name;
  p.ranked_only = true;
  const std::vector<double> conf = rank_confidences(c.x.size());
  for (std::size_t a = 0; a < keys.size(); ++a) {
    std::vector<Row>& r = rows[a];
    std::sort(r.begin(), r.end(), [](const Row& u, const Row& v) { return u.frame < v.frame; });
    const std::string who = "case " + keys[a].first + " track " + keys[a].second;
    for (std::size_t t = 1; t < r.size(); ++t)
      if (r[t].frame != r[t - 1].frame + 1)
        fail(name, r[t].line, "frame_id", who + " jumps from frame " + std::to_string(r[t - 1].frame) + " to " +
                                              std::to_string(r[t].frame) + " (each predicted frame once, in a run)");
    AgentPrediction ap;
    ap.scene_id = case_scene_id(scenario, keys[a].first);
    ap.agent_id = keys[a].second;
    ap.steps = r.size();
    ap.offset = p.waypoints.size();
    ap.confidences = conf;
    ap.line = std::min_element(r.begin(), r.end(), [](const Row& u, const Row& v) { return u.line < v.line; })->line;
    for (std::size_t m = 0; m < conf.size(); ++m) {
      ap.modes.push_back(static_cast<int>(m + 1));
      for (const Row& row : r) p.waypoints.push_back(row.xy[m]);
    }
    p.agents.push_back(std::move(ap));
  }
  return p;
}

std::string format_submission(const Predictions& p) {
  std::size_t modes = 0;
  for (const AgentPrediction& a : p.agents) modes = std::max(modes, std::min<std::size_t>(a.hypotheses(), kSubmissionModes));
  std::string out = "case_id,track_id,frame_id,timestamp_ms,agent_type,track_to_predict";
  for (std::size_t m = 1; m <= modes; ++m) out += ",x" + std::to_string(m) + ",y" + std::to_string(m);
  out += '\n';
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < p.agents.size(); ++i) {
    const AgentPrediction& a = p.agents[i];
    const std::string case_id = case_of_scene(a.scene_id);
    if (case_id.empty())
      throw FeasibilityError("cannot write a benchmark submission: scene '" + a.scene_id +
                             "' is not a benchmark case (read from a file with a case_id column)");
    if (a.hypotheses() == 0) continue;
    order.resize(a.hypotheses());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](std::size_t u, std::size_t v) { return a.confidences[u] > a.confidences[v]; });
    for (std::size_t t = 0; t < a.steps; ++t) {
      const long long frame = kCasePresentFrame + static_cast<long long>(t) + 1;
      out += case_id + "," + a.agent_id + "," + std::to_string(frame) + "," + std::to_string(frame * 100) + ",car,1";
      for (std::size_t m = 0; m < modes; ++m) {  // fewer hypotheses: the least confident repeated
        const Point& w = p.hypothesis(i, order[std::min(m, order.size() - 1)])[t];
        out += ',';
        csv::append_number(out, w.x);
        out += ',';
        csv::append_number(out, w.y);
      }
      out += '\n';
    }
  }
  return out;
}

}  // namespace internal
}  // namespace catf::feasibility
