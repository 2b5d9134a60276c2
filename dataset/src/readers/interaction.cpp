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

}  // namespace

std::vector<Recording> parse_interaction_csv(const std::string& text, const std::string& name) {
  csv::CsvReader reader(text, name);  // skips a UTF-8 byte order mark
  std::vector<std::string_view> fields;
  if (!reader.next(fields)) throw DataError(name + ": empty file, expected an INTERACTION CSV header");
  // Column names match without regard to case ("X" is x).
  const std::vector<std::string_view> header = fields;
  const auto col = [&](const char* key) {
    const std::size_t c = csv::column(header, key);
    return c == std::string::npos ? -1 : static_cast<int>(c);
  };
  const int c_track = col("track_id"), c_frame = col("frame_id"), c_x = col("x"), c_y = col("y");
  for (const char* key : {"track_id", "frame_id", "x", "y"})
    if (col(key) < 0) fail(name, reader.line(), std::string("header has no column '") + key + "' (INTERACTION CSV: track_id,frame_id,timestamp_ms,agent_type,x,y,vx,vy,psi_rad,length,width)");
  const int c_ts = col("timestamp_ms"), c_type = col("agent_type"), c_vx = col("vx"), c_vy = col("vy"),
            c_psi = col("psi_rad"), c_len = col("length"), c_wid = col("width"), c_case = col("case_id"),
            c_predict = col("track_to_predict");
  const bool has_v = c_vx >= 0 && c_vy >= 0, has_extent = c_len >= 0 && c_wid >= 0;
  const std::size_t ncols = header.size();

  std::vector<CaseRows> cases;
  std::unordered_map<std::string, std::size_t> case_index;
  std::string case_key, id;
  while (reader.next(fields)) {
    const std::size_t line_no = reader.line();
    if (fields.size() != ncols)
      fail(name, line_no, "has " + std::to_string(fields.size()) + " fields, the header has " + std::to_string(ncols));
    const auto number = [&](int c, const char* field) {
      double v = 0.0;
      if (!csv::parse_double(fields[static_cast<std::size_t>(c)], v) || !std::isfinite(v))
        fail(name, line_no, std::string("field '") + field + "': '" + std::string(fields[static_cast<std::size_t>(c)]) + "' is not a finite number");
      return v;
    };
    const auto integer = [&](int c, const char* field) {
      long long v = 0;
      if (!csv::parse_integral(fields[static_cast<std::size_t>(c)], v))
        fail(name, line_no, std::string("field '") + field + "': '" + std::string(fields[static_cast<std::size_t>(c)]) + "' is not an integer");
      return v;
    };
    Row row;
    row.line = line_no;
    row.frame = integer(c_frame, "frame_id");
    if (std::llabs(row.frame) > (std::int64_t{1} << 40)) fail(name, line_no, "field 'frame_id': out of range");
    row.timestamp = c_ts >= 0 ? integer(c_ts, "timestamp_ms") : 0;
    AgentState& s = row.state;
    s.x = number(c_x, "x");
    s.y = number(c_y, "y");
    if (has_v) {
      s.vx = number(c_vx, "vx");
      s.vy = number(c_vy, "vy");
    }
    // The benchmark leaves psi_rad, length and width empty for pedestrians and cyclists: the
    // heading then follows the velocity, the extent is a person's.
    const auto empty = [&](int c) { return fields[static_cast<std::size_t>(c)].empty(); };
    bool heading_given = c_psi >= 0 && !empty(c_psi);
    if (heading_given) s.heading = number(c_psi, "psi_rad");
    if (has_extent && !(empty(c_len) && empty(c_wid))) {
      s.length = number(c_len, "length");
      s.width = number(c_wid, "width");
      if (s.length < 0 || s.width < 0) fail(name, line_no, "negative length or width");
    } else {
      s.length = kDefaultLength, s.width = kDefaultWidth;
    }
    row.has_heading = heading_given || c_psi < 0;  // a file without the column: derived for all
    id.assign(fields[static_cast<std::size_t>(c_track)]);
    if (id.empty()) fail(name, line_no, "field 'track_id' is empty");
    case_key = c_case >= 0 ? feasibility::canonical_case_id(fields[static_cast<std::size_t>(c_case)]) : std::string();
    auto [cit, new_case] = case_index.emplace(case_key, cases.size());
    if (new_case) cases.push_back(CaseRows{case_key, c_predict >= 0, {}, {}});
    CaseRows& c = cases[cit->second];
    auto [tit, new_track] = c.by_id.emplace(id, c.tracks.size());
    if (new_track) c.tracks.push_back(TrackRows{id, c_type >= 0 ? std::string(fields[static_cast<std::size_t>(c_type)]) : "unknown", {}});
    TrackRows& t = c.tracks[tit->second];
    if (c_predict >= 0 && fields[static_cast<std::size_t>(c_predict)] == "1") t.to_predict = true;
    if (c_type >= 0 && fields[static_cast<std::size_t>(c_type)] != t.type)
      fail(name, line_no, "track " + id + " changes agent_type from '" + t.type + "' to '" + std::string(fields[static_cast<std::size_t>(c_type)]) + "'");
    t.rows.push_back(row);
  }
  if (cases.empty()) throw DataError(name + ": no rows after the header");
  std::vector<Recording> out;
  for (CaseRows& c : cases) out.push_back(build(c, name, has_v, c_psi >= 0, c_ts >= 0, c_case >= 0));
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
