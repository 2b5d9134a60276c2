// What a model is: its kind, the inputs it reads and the sizes of its layers. One struct, built
// from a preset in one place (make_config) and stored as text in every model file.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "catf/common/json.h"
#include "catf/predictor/error.h"

namespace catf::predictor {

enum class ModelKind : std::uint8_t {
  Catf,              // raster CNN + transformer encoder-decoder (the paper's CATF)
  CatfLinear,        // CATF with linear attention (eq. 4): CATF_l
  Tf,                // the transformer without the raster
  Mtp,               // Cui et al.'s MTP: CNN over the raster + agent state -> K trajectories, best-mode loss
  RasterCnn,         // l5kit's raster-only ResNet regressor, one trajectory
  ConstantVelocity,  // the last step's displacement repeated; nothing to train
  Trajectron,        // Ivanovic & Pavone's Trajectron: LSTMs over the history and the neighbours, a discrete CVAE, a GRU decoder
};

// "catf", "catf_l", "tf", "mtp", "raster_cnn", "trajectron", "cv"; throws PredictorError otherwise.
ModelKind parse_kind(const std::string& name);
const char* kind_name(ModelKind kind);
bool is_transformer(ModelKind kind);  // Catf, CatfLinear, Tf
bool uses_raster(ModelKind kind);     // Catf, CatfLinear, Mtp, RasterCnn
bool uses_neighbours(ModelKind kind); // Trajectron (features.h: the neighbours' summed states)

// The speed bins (m/s, upper ends) of ModelConfig::stay_probabilities: an agent slower than the
// last end is stopped.
inline constexpr std::array<double, 5> kStayBinEnds = {0.05, 0.1, 0.2, 0.35, 0.5};
// ModelConfig::top_confidences: kConfidenceBins equal bins of [0, 1] for each speed class (m/s,
// upper ends of all but the last: stopped, slow, fast, faster; by the history speed).
inline constexpr int kConfidenceBins = 10;
inline constexpr std::array<double, 3> kConfidenceSpeedEnds = {0.5, 5.0, 10.0};
inline constexpr int kConfidenceClasses = static_cast<int>(kConfidenceSpeedEnds.size()) + 1;

struct ModelConfig {
  ModelKind kind = ModelKind::Catf;
  std::string preset = "cpu";

  // Inputs. The encoder reads history + 1 states (t-history..t); the model predicts `future`
  // steps (H) as `modes` (K) hypotheses. The raster is raster_size x raster_size RGB at
  // raster_resolution metres per pixel, the agent at a quarter from the left, heading right.
  int history = 10;
  int future = 50;
  int modes = 6;
  int raster_size = 64;
  double raster_resolution = 1.0;
  double dt = 0.1;  // seconds per step of the data the model was trained on (for documentation)

  // The CNN backbone: "conv_tiny" (four strided convolutions, the cpu preset: about 5x cheaper
  // to train than mnv3_tiny here), "mnv3_tiny" or "mnv3_small" (MobileNetV3-style, trained from
  // scratch), and for RasterCnn "resnet_tiny" or "resnet18".
  std::string backbone = "conv_tiny";

  // Transformer: d_model = heads x d_k, feed-forward width ffn, `layers` encoder and decoder layers.
  // Trajectron: d_model is the width of its history and neighbour LSTMs and of its future
  // encoder; its GRU decoder is twice as wide; its latent variable takes `modes` values.
  int d_model = 64;
  int layers = 2;
  int heads = 4;
  int ffn = 256;
  std::string activation = "sigmoid";  // the feed-forward's activation: sigmoid (the paper), relu, gelu
  double dropout = 0.1;
  int linear_p = 8;        // CATF_l: keys and values projected along the sequence to this length
  // The decoder. "autoregressive" (the paper's): tokens of decoder_chunk steps decoded one after
  // the other, each reading the previous ones' positions (teacher forcing in training).
  // "queries": K learned mode queries decoded in parallel (self-attention across the modes,
  // cross-attention to the encoder), each giving its whole trajectory as offsets from the
  // constant-velocity extrapolation and its confidence from its own decoded state; training and
  // inference run the same computation.
  std::string decoder = "autoregressive";
  // The queries decoder's hypotheses (0: modes). With more than `modes`, the model decodes this
  // many and chooses its K outputs at the end: by confidence, each chosen hypothesis absorbing
  // the confidence of the others whose end point lies within merge_radius metres of its own (so
  // confidence spread over near-identical hypotheses is pooled); training sees all of them.
  int decoder_modes = 0;
  double merge_radius = 2.0;
  // How the K outputs are chosen and ranked (queries decoder). "confidence": as above.
  // "coverage": greedily, each next output the hypothesis that most lowers the expected distance
  // from the model's own mixture of hypotheses to the nearest output chosen, the distance being
  // the mean displacement capped at merge_radius (a weighted k-medoids; the first is the best
  // single guess under the mixture, the cap keeping it in a dense group of hypotheses: uncapped,
  // it compromised between a parked car staying and starting). So the k most confident outputs
  // suit minADE_k for every k, and confidence spread over similar hypotheses no longer decides
  // the top one (docs/experiments/mode_selection.md). Their confidences are rank_confidences[t]
  // for the t-th chosen: the share of validation samples whose rank-t output was the closest to
  // the truth (Laplace-smoothed, made non-increasing), set by training and by catf calibrate;
  // without them, linear in the rank.
  std::string mode_selection = "confidence";
  std::vector<double> rank_confidences;
  // Coverage's cap for an agent moving at `stationary_speed` m/s or faster at t: -1 the same as
  // merge_radius, 0 none. The cap exists for stopped cars (uncapped, their first output
  // compromised between staying and starting); a moving car's best single guess is the uncapped
  // medoid (docs/experiments/moving_cap.md).
  double coverage_cap_moving = -1.0;
  // Coverage weighs the hypotheses by softmax(logits / coverage_temperature): below 1 the first
  // output moves towards the most probable hypothesis, above 1 towards the medoid of them all.
  // 1: the mixture as trained. Set by catf calibrate (--set), chosen on validation.
  double coverage_temperature = 1.0;
  // The first output of an agent moving at stationary_speed or faster: "medoid", the hypothesis
  // coverage chose first (the best single guess among them), or "median", at each step the
  // geometric median of all the hypotheses under the mixture's weights (what minimises the
  // expected displacement, ADE, under the mixture; not one of them). Set by catf calibrate.
  std::string first_output = "medoid";
  double stationary_speed = 0.5;
  // Stopped agents (coverage; predictor/src/stationary.h): an agent whose speed over its observed
  // history is in bin b of kStayBinEnds gets a "stay" hypothesis (every waypoint where it is at
  // t) in the pool the K outputs are chosen from, weighing stay_probabilities[b] (on the road) or
  // stay_probabilities[5 + b] (its position at t not drivable: Features::off_road), the model's
  // own hypotheses weighing the rest. So a parked car's best single guess is to stay put unless
  // its history says otherwise, however its raster looks (a car parked off the mapped road).
  // Measured by catf calibrate on validation: the share of that entry's samples that stayed
  // within 1 m. Empty: no stay hypothesis.
  std::vector<double> stay_probabilities;
  // The outputs' confidences (coverage). "rank": rank_confidences, the same for every agent.
  // "mass": each output's share of the pooled mixture nearest to it, per agent, uncalibrated
  // (what catf calibrate measures). "calibrated": the first output's mass mapped through
  // top_confidences (the share of validation samples whose first output was the closest, in
  // kConfidenceBins equal bins of its mass for each of the kConfidenceClasses speed classes,
  // class by class); the others share the rest in the ratios of the rank confidences, never
  // above the first.
  std::string confidences = "rank";
  std::vector<double> top_confidences;
  // Evaluation through a recording (catf eval, Python's evaluate) and a prediction loop
  // (Python's PredictorSession, OnlineConfidence) recalibrate the most confident hypothesis's
  // confidence online from the outcomes already seen, the predictions whose horizon has passed,
  // stopped and moving agents apart; this is the prior's strength (about 5x as many outcomes
  // outweigh validation's calibration). 0: off; catf eval --confidence-adapt overrides it.
  // catf/predictor/online_confidence.h, docs/experiments/online_confidence.md.
  double confidence_adapt = 0.0;
  // An ensemble: `ensemble` (> 1) networks of this configuration, trained separately (other
  // seeds) and joined by `catf ensemble`. Inference pools the members' hypotheses, each member's
  // confidences divided by their number, and chooses the K outputs from the pool by coverage;
  // the seeds' errors partly cancel. Needs mode_selection coverage; not trainable as one.
  int ensemble = 1;
  // Future steps per decoder token: 1 decodes the H steps one by one, as the paper; 5 decodes
  // H/5 tokens of 5 steps each (the cpu preset: 5x less decoder work, 5x fewer sequential steps).
  int decoder_chunk = 5;
  // 1: teacher forcing (the decoder reads the ground truth's previous positions). 2 or more:
  // each further pass reads the previous pass's own predictions (parallel scheduled sampling).
  int decoder_passes = 1;

  // MTP's hidden layer.
  int mtp_hidden = 256;

  // Trajectron: the weight of Trajectron++'s mutual-information term, I(x; z) under p(z|x) over
  // a batch, added to the ELBO. Without it the latent values collapsed onto one trajectory on
  // real traffic (minADE_6 within 0.2 m of minADE_1 after an epoch): at the start every value
  // decodes alike, so nothing makes q, and then the decoders, tell them apart. 0 = plain ELBO.
  double information_weight = 1.0;

  // Losses (transformers): the off-road surrogate L_o (eq. 9 weighting) and its margin.
  bool offroad_loss = true;
  double offroad_margin = 0.25;  // metres: hinge(d + margin), d the signed distance to the drivable area
  // 0: eq. 9's learned weighting of L_c and L_o. Above 0: a fixed one, L = L_c + offroad_weight x L_o
  // (to test whether the learned weights keep the off-road term too weak; docs/results.md).
  double offroad_weight = 0.0;
  // The agent's own place is drivable for it: waypoints within this many metres of one of its
  // observed history positions (t included) add nothing to L_o, so a car parked in a lot or a
  // driveway that the map lacks is not pulled onto the mapped road. 0: the paper's L_o.
  double offroad_own_radius = 0.0;

  // Outside the map's extent the map says nothing: recordings' maps often end a little past the
  // recorded area, and a raster that shows "not drivable" there reads as the end of the road
  // (models braked towards DR_DEU_Merging_MT's map edge). With this, the raster paints outside
  // the extent in a colour of its own (kUnmappedColour) and the off-road loss is 0 there. Off in
  // the presets: on a map as small as MT's, mostly that colour, it did far worse
  // (docs/experiments/unknown_outside_map.md).
  bool unknown_outside_map = false;
  // Short and holed histories (onboard perception: an agent that just came into view, a missed
  // detection) filled before the model reads them: the states before the first observed one
  // continued back from it at its own velocity, holes interpolated (fill_history in features.h).
  // A model trained on whole histories is on familiar ground with them; the states are marked
  // observed. Off: they stay blank (zeros, unobserved), as cut_histories trains them.
  bool history_fill = false;
  // Training: the share of samples whose raster is cropped to a random rectangle around the
  // agent, the rest painted as beyond the map (needs unknown_outside_map; see
  // BatchBuilder::crop_maps), so that large unknown areas are not new at inference.
  double map_crop = 0.0;

  // Training: the fraction of each batch's samples whose history is cut short (the oldest 1 to
  // history states blanked, as for an agent that just appeared), so that the model predicts
  // agents with less than the full history; prediction then takes such agents too.
  double partial_history = 0.0;

  // Training defaults (the command line may override).
  int batch = 64;
  double learning_rate = 1e-3;
  int warmup_epochs = 5;

  int tokens() const { return history + 1; }  // encoder sequence length
  int decoder_tokens() const { return (future + decoder_chunk - 1) / decoder_chunk; }
  int hypotheses() const;                     // modes, or 1 for RasterCnn / ConstantVelocity
};

// The preset for a kind: "cpu" (trains in minutes here) or "paper" (the paper's sizes).
// Throws PredictorError for an unknown preset.
ModelConfig make_config(ModelKind kind, const std::string& preset = "cpu");
// Checks every field; throws PredictorError naming the first bad one.
void validate(const ModelConfig& config);

// key=value lines, and back (unknown keys are an error, missing keys keep make_config's values).
std::string to_text(const ModelConfig& config);
ModelConfig config_from_text(const std::string& text, const std::string& name);
// One JSON object with every field, in to_text's order; written as a value into `out`, or alone.
void to_json(json::Writer& out, const ModelConfig& config);
std::string to_json(const ModelConfig& config);

}  // namespace catf::predictor
