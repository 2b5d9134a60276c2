// INTERACTION CSV: track_id,frame_id,timestamp_ms,agent_type,x,y,vx,vy,psi_rad,length,width; the
// prediction benchmark's case files add case_id first (and its test files interesting_agent and
// track_to_predict): each case a recording of its own (docs/dataset.md, "Benchmark cases").
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <unordered_map>

#include "catf/dataset/readers.h"
#include "catf/feasibility/interpret.h"
#include "catf/common/csv.h"
#include "io_util.h"

namespace catf::dataset {
namespace {

struct Row {
  std::int64_t frame;
  std::int64_t timestamp;
  std::size_t line;
  AgentState state;
  bool has_heading = true;  // psi_rad given (or the file has no such column: see parse)
};

struct TrackRows {
  std::string id;
  std::string type;
  std::vector<Row> rows;
  bool to_predict = false;  // track_to_predict = 1 on any of its rows
};

struct CaseRows {
  std::string key;
  bool has_to_predict = false;  // the file has a track_to_predict column
  std::vector<TrackRows> tracks;
  std::unordered_map<std::string, std::size_t> by_id;
};

constexpr double kDefaultLength = 1.0, kDefaultWidth = 0.6;  // when a file has no extent columns
using feasibility::kCaseFrames;
using feasibility::kCasePresentFrame;

// Each case's present frame and agents to predict: those marked track_to_predict, or where the
// file has no such column, every vehicle seen in each of the case's frames.
void mark_case(Recording& rec, const std::vector<TrackRows>& rows, bool has_to_predict, const std::string& name,
               const std::string& key) {
  rec.present_frame = kCasePresentFrame - rec.first_frame_id;
  if (rec.present_frame < 0 || rec.present_frame >= rec.frame_count)
    throw DataError(name + ": case " + key + " has no frame " + std::to_string(kCasePresentFrame) +
                    " (its frames run " + std::to_string(rec.first_frame_id) + ".." +
                    std::to_string(rec.first_frame_id + rec.frame_count - 1) + "; a case's present is frame 10)");
  const std::int64_t frames = std::max<std::int64_t>(rec.frame_count, kCaseFrames - rec.first_frame_id + 1);
  for (std::size_t i = 0; i < rec.tracks.size(); ++i) {
    Track& t = rec.tracks[i];
    const bool vehicle = rows[i].type.find("pedestrian") == std::string::npos && rows[i].type.find("bicycle") == std::string::npos;
    t.to_predict = has_to_predict ? rows[i].to_predict
                                  : vehicle && t.first_frame == 0 && t.observed() == static_cast<std::size_t>(frames);
  }
}
[[noreturn]] void fail(const std::string& name, std::size_t line, const std::string& what) {
  throw DataError(name + ":" + std::to_string(line) + ": " + what);
}

Recording build(CaseRows& c, const std::string& name, bool has_v, bool has_psi, bool has_ts, bool has_case) {
  Recording rec;
  rec.source = name;
  rec.format = "interaction";
  rec.scene_id = has_case ? feasibility::case_scene_id(feasibility::benchmark_scenario(name), c.key) : catf::file_stem(name);
  SpanBudget spans(name);
  for (TrackRows& t : c.tracks) {
    std::sort(t.rows.begin(), t.rows.end(), [](const Row& a, const Row& b) { return a.frame < b.frame; });
    for (std::size_t k = 1; k < t.rows.size(); ++k)
      if (t.rows[k].frame == t.rows[k - 1].frame)
        fail(name, std::max(t.rows[k].line, t.rows[k - 1].line),
             "track " + t.id + " has frame " + std::to_string(t.rows[k].frame) + " twice (also line " +
                 std::to_string(std::min(t.rows[k].line, t.rows[k - 1].line)) + ")");
    spans.track(t.id, t.rows.front().frame, t.rows.back().frame, t.rows.size(), t.rows.back().line);
  }
  const auto [lo, hi] = spans.tracks_frames();
  if (hi - lo >= (std::int64_t{1} << 31)) fail(name, 1, "frame ids span more than 2^31 frames");
  rec.first_frame_id = lo;
  rec.frame_count = hi - lo + 1;
  // dt from the timestamps of the first track with two rows.
  rec.dt = 0.1;
  if (has_ts)
    for (const TrackRows& t : c.tracks)
      if (t.rows.size() >= 2) {
        const Row& a = t.rows[0];
        const Row& b = t.rows[1];
        const double dt = static_cast<double>(b.timestamp - a.timestamp) / 1000.0 / static_cast<double>(b.frame - a.frame);
        if (!(dt > 0.0)) fail(name, b.line, "timestamp_ms does not increase with frame_id in track " + t.id);
        rec.dt = dt;
        break;
      }
  for (TrackRows& t : c.tracks) {
    const std::uint16_t type = rec.intern_type(t.type);
    std::vector<Observation> obs;
    for (Row& r : t.rows) {
      r.state.type = type;
      obs.push_back({r.frame - lo, r.state, has_v, has_psi && r.has_heading});
    }
    rec.tracks.push_back(assemble_track(t.id, obs, rec.dt));
  }
  finish_track_types(rec);
  rec.index_frames();
  if (has_case) mark_case(rec, c.tracks, c.has_to_predict, name, c.key);
  return rec;
}

// The header's columns (-1 where absent); track_id, frame_id, x and y are required.
struct Columns {
  int track = -1, frame = -1, x = -1, y = -1, ts = -1, type = -1, vx = -1, vy = -1, psi = -1, len = -1, wid = -1,
      case_id = -1, predict = -1;
  std::size_t count = 0;
  bool has_v() const { return vx >= 0 && vy >= 0; }
  bool has_extent() const { return len >= 0 && wid >= 0; }
};

Columns columns_of(const std::vector<std::string_view>& header, const std::string& name, std::size_t line) {
  // Column names match without regard to case ("X" is x).
  const auto col = [&](const char* key) {
    const std::size_t c = csv::column(header, key);
    return c == std::string::npos ? -1 : static_cast<int>(c);
  };
  Columns c;
  c.track = col("track_id"), c.frame = col("frame_id"), c.x = col("x"), c.y = col("y");
  for (const char* key : {"track_id", "frame_id", "x", "y"})
    if (col(key) < 0) fail(name, line, std::string("header has no column '") + key + "' (INTERACTION CSV: track_id,frame_id,timestamp_ms,agent_type,x,y,vx,vy,psi_rad,length,width)");
  c.ts = col("timestamp_ms"), c.type = col("agent_type"), c.vx = col("vx"), c.vy = col("vy"), c.psi = col("psi_rad");
  c.len = col("length"), c.wid = col("width"), c.case_id = col("case_id"), c.predict = col("track_to_predict");
  c.count = header.size();
  return c;
}

// One row's frame, timestamp and state.
Row read_row(const std::vector<std::string_view>& fields, const Columns& c, const std::string& name,
             std::size_t line_no) {
  const auto number = [&](int col, const char* field) {
    double v = 0.0;
    if (!csv::parse_double(fields[static_cast<std::size_t>(col)], v) || !std::isfinite(v))
      fail(name, line_no, std::string("field '") + field + "': '" + std::string(fields[static_cast<std::size_t>(col)]) + "' is not a finite number");
    return v;
  };
  const auto integer = [&](int col, const char* field) {
    long long v = 0;
    if (!csv::parse_integral(fields[static_cast<std::size_t>(col)], v))
      fail(name, line_no, std::string("field '") + field + "': '" + std::string(fields[static_cast<std::size_t>(col)]) + "' is not an integer");
    return v;
  };
  Row row;
  row.line = line_no;
  row.frame = integer(c.frame, "frame_id");
  if (std::llabs(row.frame) > (std::int64_t{1} << 40)) fail(name, line_no, "field 'frame_id': out of range");
  row.timestamp = c.ts >= 0 ? integer(c.ts, "timestamp_ms") : 0;
  AgentState& s = row.state;
  s.x = number(c.x, "x");
  s.y = number(c.y, "y");
  if (c.has_v()) {
    s.vx = number(c.vx, "vx");
    s.vy = number(c.vy, "vy");
  }
  // The benchmark leaves psi_rad, length and width empty for pedestrians and cyclists: the
  // heading then follows the velocity, the extent is a person's.
  const auto empty = [&](int col) { return fields[static_cast<std::size_t>(col)].empty(); };
  bool heading_given = c.psi >= 0 && !empty(c.psi);
  if (heading_given) s.heading = number(c.psi, "psi_rad");
  if (c.has_extent() && !(empty(c.len) && empty(c.wid))) {
    s.length = number(c.len, "length");
    s.width = number(c.wid, "width");
    if (s.length < 0 || s.width < 0) fail(name, line_no, "negative length or width");
  } else {
    s.length = kDefaultLength, s.width = kDefaultWidth;
  }
  row.has_heading = heading_given || c.psi < 0;  // a file without the column: derived for all
  return row;
}

// The rows by case (one recording each) and, within a case, by track in the order first seen.
class CaseGrouping {
 public:
  CaseGrouping(const Columns& c, const std::string& name) : c_(c), name_(name) {}

  void add(const std::vector<std::string_view>& fields, const Row& row) {
    const auto field = [&](int col) { return fields[static_cast<std::size_t>(col)]; };
    id_.assign(field(c_.track));
    if (id_.empty()) fail(name_, row.line, "field 'track_id' is empty");
    case_key_ = c_.case_id >= 0 ? feasibility::canonical_case_id(field(c_.case_id)) : std::string();
    auto [cit, new_case] = case_index_.emplace(case_key_, cases.size());
    if (new_case) cases.push_back(CaseRows{case_key_, c_.predict >= 0, {}, {}});
    CaseRows& c = cases[cit->second];
    auto [tit, new_track] = c.by_id.emplace(id_, c.tracks.size());
    if (new_track) c.tracks.push_back(TrackRows{id_, c_.type >= 0 ? std::string(field(c_.type)) : "unknown", {}});
    TrackRows& t = c.tracks[tit->second];
    if (c_.predict >= 0 && field(c_.predict) == "1") t.to_predict = true;
    if (c_.type >= 0 && field(c_.type) != t.type)
      fail(name_, row.line, "track " + id_ + " changes agent_type from '" + t.type + "' to '" + std::string(field(c_.type)) + "'");
    t.rows.push_back(row);
  }

  std::vector<CaseRows> cases;

 private:
  const Columns& c_;
  const std::string& name_;
  std::unordered_map<std::string, std::size_t> case_index_;
  std::string case_key_, id_;
};

}  // namespace

std::vector<Recording> parse_interaction_csv(const std::string& text, const std::string& name) {
  csv::CsvReader reader(text, name);  // skips a UTF-8 byte order mark
  std::vector<std::string_view> fields;
  if (!reader.next(fields)) throw DataError(name + ": empty file, expected an INTERACTION CSV header");
  const Columns c = columns_of(fields, name, reader.line());
  CaseGrouping grouping(c, name);
  while (reader.next(fields)) {
    const std::size_t line_no = reader.line();
    if (fields.size() != c.count)
      fail(name, line_no, "has " + std::to_string(fields.size()) + " fields, the header has " + std::to_string(c.count));
    grouping.add(fields, read_row(fields, c, name, line_no));
  }
  if (grouping.cases.empty()) throw DataError(name + ": no rows after the header");
  std::vector<Recording> out;
  for (CaseRows& cr : grouping.cases) out.push_back(build(cr, name, c.has_v(), c.psi >= 0, c.ts >= 0, c.case_id >= 0));
  return out;
}

std::vector<Recording> read_interaction_csv(const std::string& path) {
  return parse_interaction_csv(read_file_as<DataError>(path, text_input("tracks file", true)), path);
}

std::string format_interaction_csv(const Recording& rec) {
  std::string out = "track_id,frame_id,timestamp_ms,agent_type,x,y,vx,vy,psi_rad,length,width\n";
  out.reserve(out.size() + 80 * rec.tracks.size() * 100);
  char buf[256];
  const double dt_ms = rec.dt * 1000.0;
  for (const Track& t : rec.tracks) {
    for (std::size_t k = 0; k < t.states.size(); ++k) {
      if (!t.present[k]) continue;
      const AgentState& s = t.states[k];
      const std::int64_t frame = rec.first_frame_id + t.first_frame + static_cast<std::int64_t>(k);
      const long long ts = std::llround(static_cast<double>(frame) * dt_ms);
      const int n = std::snprintf(buf, sizeof(buf), "%s,%lld,%lld,%s,%.3f,%.3f,%.3f,%.3f,%.3f,%.2f,%.2f\n", t.id.c_str(),
                                  static_cast<long long>(frame), ts, rec.type_names.at(s.type).c_str(), s.x, s.y, s.vx, s.vy,
                                  s.heading, s.length, s.width);
      if (n < 0 || n >= static_cast<int>(sizeof(buf))) throw DataError(rec.source + ": track " + t.id + ": row too long to write");
      out.append(buf, static_cast<std::size_t>(n));
    }
  }
  return out;
}

void write_interaction_csv(const std::string& path, const Recording& recording) {
  catf::write_file_atomically(path, format_interaction_csv(recording));
}

}  // namespace catf::dataset
