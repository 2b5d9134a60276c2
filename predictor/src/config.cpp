#include "catf/predictor/config.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>
#include <limits>
#include <sstream>

#include "catf/common/csv.h"

namespace catf::predictor {

ModelKind parse_kind(const std::string& name) {
  if (name == "catf") return ModelKind::Catf;
  if (name == "catf_l" || name == "catf-l") return ModelKind::CatfLinear;
  if (name == "tf") return ModelKind::Tf;
  if (name == "mtp") return ModelKind::Mtp;
  // resnet50: the l5kit baseline's name (Houston et al. 2020); its backbone is the preset's
  // (paper: ResNet-50; cpu: resnet_tiny).
  if (name == "raster_cnn" || name == "raster-cnn" || name == "resnet50") return ModelKind::RasterCnn;
  if (name == "trajectron") return ModelKind::Trajectron;
  if (name == "cv" || name == "constant_velocity") return ModelKind::ConstantVelocity;
  throw PredictorError("unknown model kind '" + name + "' (catf, catf_l, tf, mtp, raster_cnn or resnet50, trajectron, cv)");
}

const char* kind_name(ModelKind kind) {
  switch (kind) {
    case ModelKind::Catf: return "catf";
    case ModelKind::CatfLinear: return "catf_l";
    case ModelKind::Tf: return "tf";
    case ModelKind::Mtp: return "mtp";
    case ModelKind::RasterCnn: return "raster_cnn";
    case ModelKind::Trajectron: return "trajectron";
    case ModelKind::ConstantVelocity: return "cv";
  }
  return "?";
}

bool is_transformer(ModelKind kind) {
  return kind == ModelKind::Catf || kind == ModelKind::CatfLinear || kind == ModelKind::Tf;
}

bool uses_raster(ModelKind kind) {
  return kind == ModelKind::Catf || kind == ModelKind::CatfLinear || kind == ModelKind::Mtp ||
         kind == ModelKind::RasterCnn;
}

bool uses_neighbours(ModelKind kind) { return kind == ModelKind::Trajectron; }

int ModelConfig::hypotheses() const {
  return (kind == ModelKind::RasterCnn || kind == ModelKind::ConstantVelocity) ? 1 : modes;
}

ModelConfig make_config(ModelKind kind, const std::string& preset) {
  ModelConfig c;
  c.kind = kind;
  c.preset = preset;
  if (preset == "cpu") {
    // Sized for this project's 2-core machine (docs/design.md, "Presets"): a 64 x 64 raster at
    // 1 m/px sees 48 m ahead, 16 m behind and 32 m to each side; D 64, 2 layers, 4 heads; the
    // decoder emits 5 steps per token, so 10 sequential steps decode 5 s.
    c.raster_size = 64;
    c.raster_resolution = 1.0;
    c.backbone = kind == ModelKind::RasterCnn ? "resnet_tiny" : "conv_tiny";
    c.decoder = "queries";
    c.partial_history = is_transformer(kind) ? 0.15 : 0.0;
    c.d_model = 64;
    c.layers = 2;
    c.heads = 4;
    c.ffn = 256;
    c.linear_p = 8;
    c.decoder_chunk = 5;
    // Teacher forcing alone let the autoregressive validation error drift up after 2 epochs here
    // (exposure bias); one more pass on the model's own hypotheses kept it falling (docs/design.md).
    c.decoder_passes = 2;
    c.mtp_hidden = 256;
    c.batch = 64;
    c.learning_rate = 1e-3;
  } else if (preset == "paper") {
    // Section 4.1: D 512, N 6, h 8 (d_k 64), p 64, a 224 x 224 raster at 0.25 m/px, batch 64.
    c.raster_size = 224;
    c.raster_resolution = 0.25;
    c.backbone = kind == ModelKind::RasterCnn ? "resnet50" : "mnv3_small";
    c.decoder = "autoregressive";
    c.d_model = 512;
    c.layers = 6;
    c.heads = 8;
    c.ffn = 2048;
    c.linear_p = 64;
    c.decoder_chunk = 1;
    c.mtp_hidden = 1024;
    c.batch = 64;
    c.learning_rate = 1e-4;
  } else {
    throw PredictorError("unknown preset '" + preset + "' (cpu, paper)");
  }
  if (!uses_raster(kind)) c.raster_size = 0;
  c.offroad_loss = kind == ModelKind::Catf || kind == ModelKind::CatfLinear;
  if (kind == ModelKind::RasterCnn) c.modes = 1;
  if (kind == ModelKind::Trajectron) {
    // Its own sizes: the paper's d_model (512) is a transformer's; Trajectron's recurrent layers are far narrower.
    c.backbone = "none";
    c.d_model = preset == "paper" ? 128 : 64;
  }
  if (kind == ModelKind::ConstantVelocity) {
    c.modes = 1;
    c.raster_size = 0;
    c.backbone = "none";
  }
  return c;
}

namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw PredictorError("model configuration: " + what);
}

bool valid_rank_confidences(const std::vector<double>& q, int modes) {
  if (static_cast<int>(q.size()) != modes) return false;
  double sum = 0.0;
  for (std::size_t t = 0; t < q.size(); ++t) {
    if (!(q[t] > 0.0 && q[t] <= 1.0) || (t > 0 && q[t] > q[t - 1])) return false;
    sum += q[t];
  }
  return std::abs(sum - 1.0) < 1e-6;
}

bool valid_stay_probabilities(const std::vector<double>& q) {
  if (q.size() != 2 * kStayBinEnds.size()) return false;
  return std::all_of(q.begin(), q.end(), [](double v) { return v >= 0.0 && v <= 1.0; });
}

bool valid_top_confidences(const std::vector<double>& q) {
  if (q.size() != static_cast<std::size_t>(kConfidenceBins * kConfidenceClasses)) return false;
  for (std::size_t t = 0; t < q.size(); ++t)
    if (!(q[t] > 0.0 && q[t] <= 1.0) || (t % kConfidenceBins > 0 && q[t] < q[t - 1])) return false;
  return true;
}

// A name in the configuration: a short word (it is written into text and JSON as it is).
bool plain_word(const std::string& v) {
  if (v.empty() || v.size() > 64) return false;
  for (const char ch : v)
    if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '_' && ch != '-' && ch != '.') return false;
  return true;
}

// The sizes: weights, horizons, modes, the time step and the raster.
void validate_sizes(const ModelConfig& c) {
  // The largest weight matrices, before any is allocated (a file's configuration is its word):
  // a transformer's layers, MTP's head. 2^30 weights are 4 GiB.
  constexpr double kMaxWeights = 1073741824.0;
  if (is_transformer(c.kind))
    require(static_cast<double>(c.layers) * c.d_model * (4.0 * c.d_model + 2.0 * c.ffn) * c.ensemble <= kMaxWeights,
            "layers x d_model x (4 d_model + 2 ffn) x ensemble must be at most 2^30 weights");
  if (c.kind == ModelKind::Mtp)
    require(c.mtp_hidden <= 65536 && static_cast<double>(c.mtp_hidden) * c.modes * (2.0 * c.future + 1.0) <= kMaxWeights,
            "mtp_hidden must be at most 65536, and mtp_hidden x modes x (2 future + 1) at most 2^30 weights");
  require(c.history >= 1 && c.history <= 1000, "history must be 1..1000 frames");
  require(c.future >= 1 && c.future <= 1000, "future must be 1..1000 steps");
  require(c.modes >= 1 && c.modes <= 64, "modes must be 1..64");
  require(c.dt > 0.0 && std::isfinite(c.dt), "dt must be positive");
  if (uses_raster(c.kind)) {
    require(c.raster_size >= 16 && c.raster_size <= 1024, "raster_size must be 16..1024 for this kind");
    require(c.raster_resolution > 0.0 && std::isfinite(c.raster_resolution), "raster_resolution must be positive");
  } else {
    require(c.raster_size == 0, "raster_size must be 0 for a kind without raster");
  }
}

// Each kind's backbones.
void validate_backbone(const ModelConfig& c) {
  if (c.kind == ModelKind::RasterCnn) {
    require(c.backbone == "resnet_tiny" || c.backbone == "resnet18" || c.backbone == "resnet50",
            "backbone of raster_cnn: resnet_tiny, resnet18 or resnet50");
    require(c.modes == 1, "raster_cnn predicts one trajectory (modes 1)");
  } else if (c.kind == ModelKind::Catf || c.kind == ModelKind::CatfLinear || c.kind == ModelKind::Mtp) {
    require(c.backbone == "conv_tiny" || c.backbone == "mnv3_tiny" || c.backbone == "mnv3_small",
            "backbone: conv_tiny, mnv3_tiny or mnv3_small");
  }
}

// The transformer's layers, decoder, outputs' selection and confidences.
void validate_transformer(const ModelConfig& c) {
  if (is_transformer(c.kind) || c.kind == ModelKind::Trajectron)
    require(c.d_model >= 4 && c.d_model <= 4096, "d_model must be 4..4096");
  if (is_transformer(c.kind)) {
    require(c.heads >= 1 && c.d_model % c.heads == 0, "d_model must be a multiple of heads");
    require(c.layers >= 1 && c.layers <= 48, "layers must be 1..48");
    require(c.ffn >= 1 && c.ffn <= 65536, "ffn must be 1..65536");
    require(c.activation == "sigmoid" || c.activation == "relu" || c.activation == "gelu",
            "activation must be sigmoid, relu or gelu");
    require(c.decoder_chunk >= 1 && c.decoder_chunk <= c.future, "decoder_chunk must be 1..future");
    require(c.decoder_passes >= 1 && c.decoder_passes <= 8, "decoder_passes must be 1..8");
    require(c.decoder == "autoregressive" || c.decoder == "queries", "decoder must be autoregressive or queries");
    require(c.decoder_modes == 0 || (c.decoder == "queries" && c.decoder_modes >= c.modes && c.decoder_modes <= 256),
            "decoder_modes must be 0, or modes..256 with the queries decoder");
    require(c.merge_radius >= 0.0 && c.merge_radius <= 100.0, "merge_radius must be 0..100 m");
    require(c.mode_selection == "confidence" || c.mode_selection == "coverage",
            "mode_selection must be confidence or coverage");
    require(c.coverage_cap_moving == -1.0 || (c.coverage_cap_moving >= 0.0 && c.coverage_cap_moving <= 100.0),
            "coverage_cap_moving must be -1 (merge_radius) or 0..100 m");
    require(c.coverage_temperature >= 0.01 && c.coverage_temperature <= 100.0, "coverage_temperature must be 0.01..100");
    require(c.stationary_speed >= 0.0 && c.stationary_speed <= 100.0, "stationary_speed must be 0..100 m/s");
    require(c.first_output == "medoid" || c.first_output == "median", "first_output must be medoid or median");
    require(c.mode_selection == "confidence" || c.decoder == "queries", "mode_selection coverage needs the queries decoder");
    require(c.rank_confidences.empty() || valid_rank_confidences(c.rank_confidences, c.modes),
            "rank_confidences must be modes non-increasing numbers in (0, 1] that sum to 1");
    require(c.ensemble == 1 || c.mode_selection == "coverage", "an ensemble needs mode_selection coverage");
    require(c.stay_probabilities.empty() || valid_stay_probabilities(c.stay_probabilities),
            "stay_probabilities must be empty or " + std::to_string(2 * kStayBinEnds.size()) + " numbers in [0, 1]");
    require(c.stay_probabilities.empty() || c.mode_selection == "coverage", "stay_probabilities need mode_selection coverage");
    require(c.confidences == "rank" || c.confidences == "mass" || c.confidences == "calibrated",
            "confidences must be rank, mass or calibrated");
    require(c.confidences == "rank" || c.mode_selection == "coverage", "confidences mass or calibrated need mode_selection coverage");
    require(c.confidence_adapt >= 0.0 && c.confidence_adapt <= 1e6, "confidence_adapt must be 0..1e6");
    require(c.confidences != "calibrated" || valid_top_confidences(c.top_confidences),
            "confidences calibrated needs top_confidences: " + std::to_string(kConfidenceClasses) + " x " +
                std::to_string(kConfidenceBins) + " numbers in (0, 1], non-decreasing within each class");
  }
}

// The ensemble, the kinds' own settings, the losses and the training schedule.
void validate_training(const ModelConfig& c) {
  require(c.ensemble >= 1 && c.ensemble <= 16, "ensemble must be 1..16 members");
  require(c.ensemble == 1 || (is_transformer(c.kind) && c.decoder == "queries"),
          "an ensemble needs a transformer kind with the queries decoder");
  if (c.kind == ModelKind::CatfLinear) require(c.linear_p >= 1 && c.linear_p <= 4096, "linear_p must be 1..4096");
  require(c.dropout >= 0.0 && c.dropout < 1.0, "dropout must be in [0, 1)");
  require(c.partial_history >= 0.0 && c.partial_history <= 1.0, "partial_history must be in [0, 1]");
  require(c.map_crop >= 0.0 && c.map_crop <= 1.0, "map_crop must be in [0, 1]");
  require(c.map_crop == 0.0 || (c.unknown_outside_map && c.raster_size > 0), "map_crop needs unknown_outside_map=1 and a raster");
  require(!c.offroad_loss || is_transformer(c.kind), "offroad_loss is for the transformer kinds (catf, catf_l, tf)");
  require(c.offroad_margin >= -10.0 && c.offroad_margin <= 10.0, "offroad_margin must be within 10 m");
  require(c.offroad_weight >= 0.0 && c.offroad_weight <= 1e6, "offroad_weight must be 0 (learned, eq. 9) or up to 1e6");
  require(c.offroad_own_radius >= 0.0 && c.offroad_own_radius <= 20.0, "offroad_own_radius must be 0..20 m");
  require(c.mtp_hidden >= 1, "mtp_hidden must be positive");
  require(c.information_weight >= 0.0 && c.information_weight <= 1e3, "information_weight must be 0..1000");
  require(c.batch >= 1, "batch must be positive");
  require(c.learning_rate > 0.0 && std::isfinite(c.learning_rate), "learning_rate must be positive");
  require(c.warmup_epochs >= 0, "warmup_epochs must be >= 0");
}

}  // namespace

void validate(const ModelConfig& c) {
  for (const std::string* word : {&c.preset, &c.backbone, &c.activation, &c.decoder, &c.mode_selection, &c.confidences})
    require(plain_word(*word), "'" + *word + "' is not a name (1..64 letters, digits, '_', '-', '.')");
  validate_sizes(c);
  validate_backbone(c);
  validate_transformer(c);
  validate_training(c);
}

namespace {

// One table drives text, parsing and JSON, so a new field is added in one place.
// How a field's text appears in the JSON: as it is (a number), quoted, or a comma list as an array.
enum class Json { Number, String, List };

struct Field {
  const char* key;
  std::function<std::string(const ModelConfig&)> get;
  std::function<void(ModelConfig&, const std::string&)> set;
  Json json;
};

std::string fmt_double(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

int to_int(const std::string& v, const char* key) {
  char* end = nullptr;
  errno = 0;
  const long x = std::strtol(v.c_str(), &end, 10);
  if (v.empty() || *end) throw PredictorError(std::string("model configuration: ") + key + " '" + v + "' is not an integer");
  if (errno == ERANGE || x < std::numeric_limits<int>::min() || x > std::numeric_limits<int>::max())
    throw PredictorError(std::string("model configuration: ") + key + " '" + v + "' is out of range");
  return static_cast<int>(x);
}

double to_double(const std::string& v, const char* key) {
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (v.empty() || *end || !std::isfinite(x))
    throw PredictorError(std::string("model configuration: ") + key + " '" + v + "' is not a number");
  return x;
}

std::string fmt_list(const std::vector<double>& values) {
  std::string out;
  for (double v : values) out += (out.empty() ? "" : ",") + fmt_double(v);
  return out;
}

std::vector<double> to_list(const std::string& v, const char* key) {
  std::vector<double> out;
  std::size_t at = 0;
  while (at < v.size()) {
    if (out.size() >= 1024) throw PredictorError(std::string("model configuration: ") + key + " has more than 1024 numbers");
    const std::size_t comma = std::min(v.find(',', at), v.size());
    out.push_back(to_double(v.substr(at, comma - at), key));
    at = comma + 1;
  }
  return out;
}

#define CATF_INT_FIELD(name) \
  Field{#name, [](const ModelConfig& c) { return std::to_string(c.name); }, \
        [](ModelConfig& c, const std::string& v) { c.name = to_int(v, #name); }, Json::Number}
#define CATF_DOUBLE_FIELD(name) \
  Field{#name, [](const ModelConfig& c) { return fmt_double(c.name); }, \
        [](ModelConfig& c, const std::string& v) { c.name = to_double(v, #name); }, Json::Number}
#define CATF_LIST_FIELD(name) \
  Field{#name, [](const ModelConfig& c) { return fmt_list(c.name); }, \
        [](ModelConfig& c, const std::string& v) { c.name = to_list(v, #name); }, Json::List}
#define CATF_STRING_FIELD(name) \
  Field{#name, [](const ModelConfig& c) { return c.name; }, [](ModelConfig& c, const std::string& v) { c.name = v; }, Json::String}

const std::vector<Field>& fields() {
  static const std::vector<Field> table = {
      Field{"kind", [](const ModelConfig& c) { return std::string(kind_name(c.kind)); },
            [](ModelConfig& c, const std::string& v) { c.kind = parse_kind(v); }, Json::String},
      CATF_STRING_FIELD(preset),
      CATF_INT_FIELD(history),
      CATF_INT_FIELD(future),
      CATF_INT_FIELD(modes),
      CATF_INT_FIELD(raster_size),
      CATF_DOUBLE_FIELD(raster_resolution),
      CATF_DOUBLE_FIELD(dt),
      CATF_STRING_FIELD(backbone),
      CATF_INT_FIELD(d_model),
      CATF_INT_FIELD(layers),
      CATF_INT_FIELD(heads),
      CATF_INT_FIELD(ffn),
      CATF_STRING_FIELD(activation),
      CATF_DOUBLE_FIELD(dropout),
      CATF_INT_FIELD(linear_p),
      CATF_STRING_FIELD(decoder),
      CATF_INT_FIELD(decoder_modes),
      CATF_DOUBLE_FIELD(merge_radius),
      CATF_STRING_FIELD(mode_selection),
      CATF_LIST_FIELD(rank_confidences),
      CATF_DOUBLE_FIELD(coverage_cap_moving),
      CATF_DOUBLE_FIELD(coverage_temperature),
      CATF_STRING_FIELD(first_output),
      CATF_DOUBLE_FIELD(stationary_speed),
      CATF_LIST_FIELD(stay_probabilities),
      CATF_STRING_FIELD(confidences),
      CATF_LIST_FIELD(top_confidences),
      CATF_DOUBLE_FIELD(confidence_adapt),
      CATF_INT_FIELD(ensemble),
      CATF_INT_FIELD(decoder_chunk),
      CATF_INT_FIELD(decoder_passes),
      CATF_INT_FIELD(mtp_hidden),
      CATF_DOUBLE_FIELD(information_weight),
      CATF_DOUBLE_FIELD(partial_history),
      CATF_DOUBLE_FIELD(map_crop),
      Field{"offroad_loss", [](const ModelConfig& c) { return std::string(c.offroad_loss ? "1" : "0"); },
            [](ModelConfig& c, const std::string& v) {
              if (v != "0" && v != "1") throw PredictorError("model configuration: offroad_loss must be 0 or 1");
              c.offroad_loss = v == "1";
            },
            Json::Number},
      CATF_DOUBLE_FIELD(offroad_margin),
      CATF_DOUBLE_FIELD(offroad_weight),
      CATF_DOUBLE_FIELD(offroad_own_radius),
      Field{"unknown_outside_map", [](const ModelConfig& c) { return std::string(c.unknown_outside_map ? "1" : "0"); },
            [](ModelConfig& c, const std::string& v) {
              if (v != "0" && v != "1") throw PredictorError("model configuration: unknown_outside_map must be 0 or 1");
              c.unknown_outside_map = v == "1";
            },
            Json::Number},
      Field{"history_fill", [](const ModelConfig& c) { return std::string(c.history_fill ? "1" : "0"); },
            [](ModelConfig& c, const std::string& v) {
              if (v != "0" && v != "1") throw PredictorError("model configuration: history_fill must be 0 or 1");
              c.history_fill = v == "1";
            },
            Json::Number},
      CATF_INT_FIELD(batch),
      CATF_DOUBLE_FIELD(learning_rate),
      CATF_INT_FIELD(warmup_epochs),
  };
  return table;
}

}  // namespace

std::string to_text(const ModelConfig& config) {
  std::string out;
  for (const Field& f : fields()) out += std::string(f.key) + "=" + f.get(config) + "\n";
  return out;
}

ModelConfig config_from_text(const std::string& text, const std::string& name) {
  // Kind and preset first: they choose the defaults the other keys override.
  std::map<std::string, std::string> values;
  std::istringstream in(text);
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    const std::size_t eq = line.find('=');
    if (eq == std::string::npos)
      throw PredictorError(name + ": configuration line " + std::to_string(number) + " has no '='");
    const std::string key = line.substr(0, eq);
    bool known = false;
    for (const Field& f : fields()) known = known || key == f.key;
    if (!known) throw PredictorError(name + ": unknown configuration key '" + key + "'");
    values[key] = line.substr(eq + 1);
  }
  try {
    const ModelKind kind = values.count("kind") ? parse_kind(values["kind"]) : ModelKind::Catf;
    ModelConfig c = make_config(kind, values.count("preset") ? values["preset"] : "cpu");
    // Files written before these keys existed: the autoregressive decoder and the MobileNetV3
    // backbone were the only ones then.
    if (!values.count("decoder")) c.decoder = "autoregressive";
    if (!values.count("partial_history")) c.partial_history = 0.0;
    if (!values.count("backbone") && c.backbone == "conv_tiny") c.backbone = "mnv3_tiny";
    for (const Field& f : fields())
      if (auto it = values.find(f.key); it != values.end()) f.set(c, it->second);
    validate(c);
    return c;
  } catch (const PredictorError& e) {
    throw PredictorError(name + ": " + e.what());
  }
}

void to_json(json::Writer& out, const ModelConfig& config) {
  // A field's text read back (%.17g is exact): integers as integers, doubles in the writer's form.
  const auto number = [&](const std::string& text, const char* key) {
    long long i = 0;
    if (csv::parse_int(text, i))
      out.value(i);
    else
      out.value(to_double(text, key));
  };
  out.begin_object();
  for (const Field& f : fields()) {
    out.key(f.key);
    const std::string v = f.get(config);
    if (f.json == Json::String) {
      out.value(v);
    } else if (f.json == Json::List) {
      out.begin_array();
      for (double x : to_list(v, f.key)) out.value(x);
      out.end_array();
    } else {
      number(v, f.key);
    }
  }
  out.end_object();
}

std::string to_json(const ModelConfig& config) {
  json::Writer out;
  to_json(out, config);
  return out.take();
}

}  // namespace catf::predictor
