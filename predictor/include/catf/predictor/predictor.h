// Inference: a trained model (or the constant-velocity baseline) predicting K hypotheses of H
// steps with confidences for many agents at once. libtorch stays behind the pimpl: this header
// needs none of it.
//
//   const catf::predictor::Predictor model = catf::predictor::Predictor::load("model.catf");
//   catf::predictor::MapContext context(&map, index, model.feature_spec());
//   auto refs = catf::predictor::agents_at_frame(recordings[0], 0, frame, model.feature_spec());
//   catf::predictor::Features features{model.feature_spec()};
//   catf::predictor::append_features(features, recordings, refs, context, 0);
//   std::vector<catf::predictor::AgentForecast> forecasts = model.predict(features);
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "catf/dataset/tracks.h"
#include "catf/feasibility/predictions.h"
#include "catf/feasibility/report.h"
#include "catf/map/geometry.h"
#include "catf/map/grid_index.h"
#include "catf/predictor/config.h"
#include "catf/predictor/error.h"
#include "catf/predictor/features.h"
#include "catf/predictor/runtime.h"  // tune_allocator, set_threads: once declared here

namespace catf::predictor {

// One agent's forecast in the map frame: hypothesis k's waypoint at step t (0-based) is
// xy[k * steps + t]; confidences sum to 1.
struct AgentForecast {
  std::string scene_id, agent_id;
  std::int64_t frame_id = 0;
  map::Point origin;                // the agent's position at t
  std::size_t steps = 0;
  std::vector<double> confidences;  // one per hypothesis
  std::vector<map::Point> xy;
  std::size_t hypotheses() const { return confidences.size(); }
};

// What a model file says besides its weights.
struct ModelInfo {
  std::string path;
  std::uint32_t version = 0;
  ModelConfig config;
  std::string trained;  // one JSON object: epochs, samples, best validation metrics, the data
};

class Predictor {
 public:
  // Loads a model file written by train() (constant_velocity() is the baseline, which has none).
  // Throws PredictorError naming the file when it is missing, truncated, corrupted (checksum),
  // of another version, or does not fit its configuration.
  static Predictor load(const std::string& path);
  // The bundled default model (bundled_model_path("catf_cpu")).
  static Predictor load_default();
  static Predictor constant_velocity(int history = 10, int future = 50);
  // A randomly initialised (untrained) model of a configuration, its weights drawn from `seed`
  // (libtorch's global generator is left as it was): for benchmarks and tests.
  static Predictor untrained(const ModelConfig& config, std::uint64_t seed = 1);

  const ModelConfig& config() const;
  const ModelInfo& info() const;
  std::size_t parameters() const;  // learnable numbers (0 for the constant-velocity baseline)
  double parameter_l2() const;     // the L2 norm of all of them together
  // The weights of the transformer kinds' losses {L_c, L_o}: eq. 9's learned 1 / sigma^2 (L_o's
  // stays 1 when trained without the off-road loss), or {1, offroad_weight} when that is fixed;
  // empty for the other kinds and ensembles.
  std::vector<double> loss_weights() const;
  // The features this model reads (without futures).
  FeatureSpec feature_spec() const;

  // Predicts for every agent in `features` (whose spec must match feature_spec() in history and
  // raster), in batches of `batch` agents. Thread-safe: calls on one Predictor are serialised.
  std::vector<AgentForecast> predict(const Features& features, std::size_t batch = 256) const;
  // The same, leaving the hypotheses in each agent's frame and as float arrays: for every agent
  // i, xy[(i * K + k) * H * 2 + 2 t + {0,1}] and conf[i * K + k]. Reuses the caller's vectors.
  void predict_agent_frame(const Features& features, std::vector<float>& xy, std::vector<float>& conf,
                           std::size_t batch = 256) const;

  Predictor(Predictor&&) noexcept;
  Predictor& operator=(Predictor&&) noexcept;
  ~Predictor();

  struct Impl;

 private:
  explicit Predictor(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// The file of a bundled model (NAME or NAME.catf: "catf_cpu", the default; "catf_town_cpu"),
// looked for in $CATF_MODEL_DIR, then beside this library: an installation's share/catf/models
// (PREFIX/lib/.. ) or a build tree's data/models. Throws PredictorError saying where it looked.
std::string bundled_model_path(const std::string& name);
inline constexpr const char* kDefaultModel = "catf_cpu";
// A model named as the commands' --model names it: a path when NAME is a file or has a '/',
// else the bundled model NAME. Throws PredictorError saying both where neither is found.
std::string model_path(const std::string& name);

// A model file's checksum (FNV-1a 64 of everything before it, checked by every reader).
std::uint64_t model_checksum(const std::string& path);

// Reads a model file's header and configuration without its weights (checks the checksum).
ModelInfo read_model_info(const std::string& path);

// Writes the model at `path` to `out` (atomically; the weights unchanged) with its K outputs
// chosen by coverage (ModelConfig::mode_selection), measured on `features`, which need futures
// and should be samples the model was not trained on: the stay probabilities of stopped agents
// (ModelConfig::stay_probabilities), the rank confidences and the calibrated per-agent
// confidences (ModelConfig::confidences, top_confidences). Returns the rank confidences.
// `selection` ("KEY=VALUE" lines of merge_radius, coverage_cap_moving or stationary_speed)
// changes how the outputs are chosen first; stay=0 leaves out the stay hypothesis and
// confidences=rank the per-agent confidences. Needs a queries-decoder model; throws
// PredictorError otherwise.
std::vector<double> calibrate_ranks(const std::string& path, const Features& features, const std::string& out,
                                    std::size_t batch = 256, const std::vector<std::string>& selection = {});
// `config` with `selection`'s KEY=VALUE lines applied (merge_radius, coverage_cap_moving or
// stationary_speed only); throws PredictorError naming a line it refuses.
ModelConfig with_selection(const ModelConfig& config, const std::vector<std::string>& selection);

// Joins separately trained models (2..16 files of one configuration, queries decoder: e.g. one
// recipe trained with other seeds) into an ensemble model at `out` (ModelConfig::ensemble),
// written atomically. Its rank confidences are linear until calibrate_ranks measures them.
// Returns its configuration. Throws PredictorError naming the member that does not fit.
ModelConfig join_ensemble(const std::vector<std::string>& members, const std::string& out);
// The member `member` (0-based) of the ensemble at `path`, written alone to `out` (atomically), its
// weights as they were joined and its outputs chosen by coverage with linear rank confidences
// until catf calibrate measures them (the pool's calibration is not the member's). Returns its
// configuration; throws PredictorError naming the file for a model that is not an ensemble or a
// member it does not have.
ModelConfig ensemble_member(const std::string& path, int member, const std::string& out);

// Forecasts as the feasibility part's predictions (long format, modes 0..K-1), for writing,
// filtering and metrics.
feasibility::Predictions to_predictions(const std::vector<AgentForecast>& forecasts);
// The features' futures as ground truth (map frame), in the same agent order.
feasibility::GroundTruth to_ground_truth(const Features& features);
// The features' agents at t as the feasibility checks see them (catf/feasibility/report.h): the
// position, heading and velocity at t from the pose and the last history state, and the own
// place from the observed history states, off_road from Features::off_road. The features hold
// no extents or types: a mid-size
// car's footprint (4.5 x 1.8 m) and limits. No stationary agents (collisions are not checked).
std::vector<feasibility::AgentAtT> agents_at_t(const Features& features);
// agents_at_t, where `recordings` (the features' own, read again) have the agent at its sample's
// frame replaced by what catf feasibility sees from the track (its box's extents and type, its
// own place) with the agents stationary at t (for 10 s, or off `index`'s road) as obstacles:
// scenes[agent.scene], scene 0 empty for the agents no track matched. For the filter's collision
// test (catf predict --filter).
struct AgentsAndObstacles {
  std::vector<feasibility::AgentAtT> agents;
  std::vector<feasibility::StationaryAgents> scenes;
};
AgentsAndObstacles agents_with_obstacles(const Features& features, const std::vector<dataset::Recording>& recordings,
                                         const map::GridIndex* index);


}  // namespace catf::predictor
