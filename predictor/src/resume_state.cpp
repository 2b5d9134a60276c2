#include "resume_state.h"

#include <charconv>
#include <cmath>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "catf/common/csv.h"
#include "catf/common/json.h"
#include "catf/predictor/error.h"

namespace catf::predictor::internal {
namespace {

// Both forms are read into the same flat pairs (a list as its comma text, a JSON null as "nan"),
// and one set of keys turns them into the state.
using Pairs = std::map<std::string, std::string>;

struct StateText {
  Pairs state;
  std::vector<Pairs> records;
};

// The resume file's state is text this program wrote: a value that does not parse means the file
// is damaged (its checksum passed, so by hand), and is refused naming the key. Absent keys keep
// their defaults (files from before a key existed).
class StateReader {
 public:
  explicit StateReader(const std::string& name) : name_(name) {}

  double number(const Pairs& kv, const std::string& key, double fallback = 0.0) const {
    const auto it = kv.find(key);
    if (it == kv.end()) return fallback;
    double v = 0.0;
    if (!csv::parse_double(it->second, v)) bad(key, it->second);
    return v;
  }
  long long integer(const Pairs& kv, const std::string& key) const {
    const auto it = kv.find(key);
    if (it == kv.end()) return 0;
    long long v = 0;
    if (!csv::parse_int(it->second, v) || v < 0) bad(key, it->second);
    return v;
  }
  std::uint64_t unsigned_integer(const Pairs& kv, const std::string& key) const {
    const std::string& text = kv.at(key);
    std::uint64_t v = 0;
    const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (text.empty() || ec != std::errc() || ptr != text.data() + text.size()) bad(key, text);
    return v;
  }
  std::vector<double> list(const Pairs& kv, const std::string& key) const {
    std::vector<double> v;
    const auto it = kv.find(key);
    if (it == kv.end() || it->second.empty()) return v;
    std::istringstream in(it->second);
    std::string item;
    while (std::getline(in, item, ',')) {
      double x = 0.0;
      if (!csv::parse_double(item, x)) bad(key, it->second);
      v.push_back(x);
    }
    return v;
  }
  [[noreturn]] void bad(const std::string& key, const std::string& value) const {
    throw PredictorError(name_ + ": the training state's '" + key + "' is not a number: '" + value + "'");
  }
  const std::string& name() const { return name_; }

 private:
  std::string name_;
};

// ---------------------------------------------------------------- the two forms, as pairs

// key=value lines, and "record key=value key=value ..." lines: the files of runs before the JSON.
StateText read_pairs(const std::string& text) {
  StateText out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("record ", 0) == 0) {
      Pairs& kv = out.records.emplace_back();
      std::istringstream fields(line.substr(7));
      std::string tok;
      while (fields >> tok) {
        const std::size_t eq = tok.find('=');
        if (eq != std::string::npos) kv[tok.substr(0, eq)] = tok.substr(eq + 1);
      }
      continue;
    }
    const std::size_t eq = line.find('=');
    if (eq != std::string::npos) out.state[line.substr(0, eq)] = line.substr(eq + 1);
  }
  return out;
}

// A JSON scalar's text, an array of numbers as its comma list.
std::string scalar_text(const nlohmann::json& v, const std::string& key, const StateReader& read) {
  if (v.is_null()) return "nan";
  if (v.is_number()) return v.dump();
  if (!v.is_array()) read.bad(key, v.dump());
  std::string list;
  for (const nlohmann::json& x : v) list += (list.empty() ? "" : ",") + (x.is_null() ? std::string("nan") : x.dump());
  return list;
}

Pairs json_pairs(const nlohmann::json& object, const StateReader& read) {
  Pairs kv;
  for (const auto& [key, v] : object.items())
    if (key != "records") kv[key] = scalar_text(v, key, read);
  return kv;
}

StateText read_json(const std::string& text, const StateReader& read) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw PredictorError(read.name() + ": the training state is damaged (" + e.what() + ")");
  }
  if (!j.is_object()) throw PredictorError(read.name() + ": the training state is not a JSON object");
  StateText out;
  out.state = json_pairs(j, read);
  if (j.contains("records")) {
    if (!j["records"].is_array()) read.bad("records", j["records"].dump());
    for (const nlohmann::json& r : j["records"]) {
      if (!r.is_object()) read.bad("records", r.dump());
      out.records.push_back(json_pairs(r, read));
    }
  }
  return out;
}

// ---------------------------------------------------------------- pairs -> the state

EpochRecord record_from(const Pairs& kv, const StateReader& read) {
  EpochRecord r;
  r.epoch = static_cast<int>(read.integer(kv, "epoch"));
  r.train_loss = read.number(kv, "loss");
  r.train_nll = read.number(kv, "nll");
  r.train_offroad = read.number(kv, "offroad");
  r.learning_rate = read.number(kv, "lr");
  r.samples_per_s = read.number(kv, "sps");
  r.seconds = read.number(kv, "seconds");
  r.val.samples = static_cast<std::size_t>(read.integer(kv, "val_samples"));
  r.val.nll = read.number(kv, "val_nll");
  r.val.offroad_exact = read.number(kv, "val_exact");
  r.val.offroad_count = read.number(kv, "val_count");
  for (double k : read.list(kv, "ks")) r.val.ks.push_back(static_cast<std::size_t>(k));
  r.val.min_ade = read.list(kv, "ade");
  r.val.min_fde = read.list(kv, "fde");
  r.val.offroad_rate = read.list(kv, "rate");
  r.val.min_ade.resize(r.val.ks.size());
  r.val.min_fde.resize(r.val.ks.size());
  r.val.offroad_rate.resize(r.val.ks.size());
  return r;
}

RunState state_from(const StateText& text, const StateReader& read, std::uint64_t* seed) {
  const Pairs& kv = text.state;
  if (kv.empty()) throw PredictorError(read.name() + ": not a resume file (no training state; use the .resume file)");
  RunState s;
  s.epochs_done = static_cast<int>(read.integer(kv, "epochs_done"));
  s.step = static_cast<std::int64_t>(read.integer(kv, "step"));
  s.best_epoch = static_cast<int>(read.integer(kv, "best_epoch"));
  s.best_score = read.number(kv, "best_score", std::numeric_limits<double>::infinity());
  if (std::isnan(s.best_score)) s.best_score = std::numeric_limits<double>::infinity();  // JSON's null: no best yet
  s.elapsed = read.number(kv, "elapsed");
  if (seed && kv.count("seed")) *seed = read.unsigned_integer(kv, "seed");
  if (kv.count("batch")) s.batch = static_cast<int>(read.integer(kv, "batch"));
  if (kv.count("learning_rate")) s.learning_rate = read.number(kv, "learning_rate");
  if (kv.count("warmup_epochs")) s.warmup_epochs = static_cast<int>(read.integer(kv, "warmup_epochs"));
  for (const Pairs& r : text.records) s.history.push_back(record_from(r, read));
  return s;
}

void write_record(json::Writer& out, const EpochRecord& r) {
  const std::vector<double> ks(r.val.ks.begin(), r.val.ks.end());
  out.begin_object().field("epoch", r.epoch).field("loss", r.train_loss).field("nll", r.train_nll);
  out.field("offroad", r.train_offroad).field("lr", r.learning_rate).field("sps", r.samples_per_s);
  out.field("seconds", r.seconds).field("val_samples", r.val.samples).field("val_nll", r.val.nll);
  out.field("val_exact", r.val.offroad_exact).field("val_count", r.val.offroad_count).array("ks", ks);
  out.array("ade", r.val.min_ade).array("fde", r.val.min_fde).array("rate", r.val.offroad_rate).end_object();
}

}  // namespace

std::string state_json(const RunState& s, std::uint64_t seed) {
  json::Writer out;
  out.begin_object().field("epochs_done", s.epochs_done).field("step", s.step).field("best_epoch", s.best_epoch);
  out.field("best_score", s.best_score).field("elapsed", s.elapsed).field("seed", seed).field("batch", s.batch);
  out.field("learning_rate", s.learning_rate).field("warmup_epochs", s.warmup_epochs).key("records").begin_array();
  for (const EpochRecord& r : s.history) write_record(out, r);
  return out.end_array().end_object().take();
}

RunState parse_state(const std::string& text, const std::string& name, std::uint64_t* seed) {
  const StateReader read(name);
  const std::size_t start = text.find_first_not_of(" \t\r\n");
  const bool json = start != std::string::npos && text[start] == '{';
  return state_from(json ? read_json(text, read) : read_pairs(text), read, seed);
}

}  // namespace catf::predictor::internal
