// The predictions readers' and writers' shared pieces (predictions_io.cpp and the formats'
// files): agent keys and names for messages, column and field checks, rows grouped by agent.
#pragma once

#include <algorithm>
#include <climits>
#include <cmath>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "catf/common/csv.h"
#include "catf/feasibility/predictions.h"

namespace catf::feasibility::internal {

using csv::append_field;
using csv::append_number;
using csv::column;
using csv::CsvReader;
using csv::fail;
using csv::finite_field;
using csv::integer_field;

inline constexpr std::size_t npos = std::string::npos;
inline constexpr const char* kLongHeader = "scene_id,agent_id,mode,confidence,step,x,y";

inline std::string agent_key(std::string_view scene, std::string_view agent) {
  std::string key;
  key.reserve(scene.size() + agent.size() + 1);
  key.append(scene);
  key.push_back('\x1f');
  key.append(agent);
  return key;
}

inline std::string who(const std::string& scene, const std::string& agent, const char* scene_name = "scene",
                const char* agent_name = "agent") {
  return std::string(scene_name) + " '" + scene + "' " + agent_name + " '" + agent + "'";
}

inline std::string number_text(double v) {
  std::string s;
  append_number(s, v);
  return s;
}

// Finds every named column or fails naming the first missing one.
inline std::vector<std::size_t> require_columns(const std::vector<std::string_view>& header,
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

inline void check_field_count(const CsvReader& r, const std::vector<std::string_view>& fields, std::size_t expected) {
  if (fields.size() != expected)
    fail(r.name(), r.line(), "expected " + std::to_string(expected) + " fields as in the header, got " +
                                 std::to_string(fields.size()));
}

inline void check_confidences(const std::string& file, AgentPrediction& a, const ReadOptions& options,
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
inline void check_first_row(std::unordered_map<std::string, std::size_t>& seen, const std::string& key, const CsvReader& reader,
                     const std::string& field, const Name& subject) {
  if (auto [it, fresh] = seen.try_emplace(key, reader.line()); !fresh)
    fail(reader.name(), reader.line(), field,
         "duplicate agent: " + subject() + " is already given at line " + std::to_string(it->second));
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
inline RowsByAgent<Row> group_by_agent(std::vector<Row>& rows, std::size_t agents) {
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
inline void check_step(const std::string& file, const Row* first, const Row* r, const Name& series) {
  const std::size_t expected = static_cast<std::size_t>(r - first) + 1;
  if (r != first && r->step == (r - 1)->step)
    fail(file, r->line, "step",
         "duplicate row: " + series() + " step " + std::to_string(r->step) + " is already given at line " +
             std::to_string((r - 1)->line));
  if (static_cast<std::size_t>(r->step) != expected)
    fail(file, r->line, "step", series() + " has no step " + std::to_string(expected) + " (steps run 1..H, once each)");
}


// The formats' own readers and writers (long_csv.cpp, l5kit_csv.cpp).
Predictions parse_long(CsvReader& reader, const std::vector<std::string_view>& header, const ReadOptions& options);
std::string format_long(const Predictions& predictions);
Predictions parse_l5kit(CsvReader& reader, const std::vector<std::string_view>& header, const ReadOptions& options);
std::string format_l5kit(const Predictions& predictions);

}  // namespace catf::feasibility::internal
