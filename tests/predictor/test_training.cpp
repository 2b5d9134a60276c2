// train(): model files, determinism, resume, interruption, corrupted files, the off-road loss.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "catf/predictor/predictor.h"
#include "checkpoint.h"
#include "nn/batch_builder.h"
#include "nn/module_io.h"
#include "nn/net.h"
#include "losses.h"
#include "replicas.h"
#include "catf/predictor/train.h"
#include "predictor/predictor_test_support.h"
#include "test_support.h"

namespace cp = catf::predictor;
namespace ci = catf::predictor::internal;
namespace fs = std::filesystem;

namespace {

struct World {
  catf::map::DrivableMap map;
  std::unique_ptr<catf::map::GridIndex> index;
  std::unique_ptr<catf::feasibility::SignedDistanceField> sdf;
  World() {
    catf::map::Polygon sq;
    sq.outer = {{-60, -60}, {60, -60}, {60, 40}, {-60, 40}};  // the arcs' poses lie within +-50 m
    catf::map::add_polygon(map, sq);
    index = std::make_unique<catf::map::GridIndex>(catf::map::GridIndex::build(map));
    catf::feasibility::SdfOptions o;
    o.resolution = 0.5;
    sdf = std::make_unique<catf::feasibility::SignedDistanceField>(catf::feasibility::SignedDistanceField::build(*index, o));
  }
};

cp::TrainData make_data(const cp::ModelConfig& c, const World& w, std::size_t n = 48) {
  cp::TrainData d;
  d.train = catf::test::arc_features(cp::FeatureSpec::of(c, true), n, 21);
  d.val = catf::test::arc_features(cp::FeatureSpec::of(c, true), 16, 22);
  d.maps.push_back({w.index.get(), w.sdf.get()});
  d.description = "arcs";
  return d;
}

// Do two model files hold the same weights? (Not their bytes: the records hold timings, and
// torch archives name module types with a per-process counter.) After the same number of epochs,
// equal weights also mean the optimiser's state was carried over a resume.
double weight_difference(const fs::path& a, const fs::path& b) {  // the largest, infinite if shapes differ
  const auto x = ci::read_checkpoint(a.string()), y = ci::read_checkpoint(b.string());
  auto nx = ci::make_net(cp::config_from_text(x.config, a.string()));
  auto ny = ci::make_net(cp::config_from_text(y.config, b.string()));
  ci::load_module(*nx, x.weights, a.string());
  ci::load_module(*ny, y.weights, b.string());
  const auto px = nx->named_parameters(), py = ny->named_parameters();
  if (px.size() != py.size()) return INFINITY;
  double most = 0.0;
  for (std::size_t i = 0; i < px.size(); ++i) {
    if (px[i].value().sizes() != py[i].value().sizes()) return INFINITY;
    most = std::max(most, (px[i].value() - py[i].value()).abs().max().item<double>());
  }
  return most;
}

bool same_weights(const fs::path& a, const fs::path& b) { return weight_difference(a, b) == 0.0; }

// Trains `o` into DIR/a.catf and DIR/b.catf, then with `other_seed` into DIR/c.catf: the same
// seed must give the same weights, another seed others.
void expect_seeded_repeatability(cp::TrainOptions o, const cp::TrainData& data, const fs::path& dir,
                                 std::uint64_t other_seed) {
  for (const char* name : {"a.catf", "b.catf"}) {
    o.out = (dir / name).string();
    cp::train(data, o);
  }
  EXPECT_TRUE(same_weights(dir / "a.catf.resume", dir / "b.catf.resume"));
  o.seed = other_seed;
  o.out = (dir / "c.catf").string();
  cp::train(data, o);
  EXPECT_FALSE(same_weights(dir / "a.catf.resume", dir / "c.catf.resume"));
}

// `epochs` of the tiny catf configuration into DIR/NAME.
cp::TrainOptions tiny_run(const fs::path& dir, const std::string& name, int epochs) {
  cp::TrainOptions o;
  o.model = catf::test::tiny_config(cp::ModelKind::Catf);
  o.epochs = epochs;
  o.out = (dir / name).string();
  return o;
}

}  // namespace

TEST(PredictorTraining, WritesModelResumeAndCurvesThatLoadAndPredict) {
  const World w;
  const fs::path dir = catf::test::temp_dir("pred_train");
  cp::TrainOptions o = tiny_run(dir, "m.catf", 2);
  o.curves_png = (dir / "m.png").string();
  int calls = 0, ends = 0;
  o.progress = [&](const cp::TrainProgress& p) {
    ++calls;
    ends += p.epoch_end;
    EXPECT_LE(p.done, p.total);
  };
  cp::TrainData data = make_data(o.model, w);
  data.description = "arcs \"quoted\" C:\\maps\ttab\x01";  // names with characters JSON must escape
  const cp::TrainReport r = cp::train(data, o);
  EXPECT_EQ(r.epochs_run, 2);
  EXPECT_EQ(r.history.size(), 2u);
  EXPECT_EQ(ends, 2);
  EXPECT_GT(calls, 2);
  EXPECT_GE(r.best_epoch, 1);
  EXPECT_TRUE(fs::exists(o.out));
  EXPECT_TRUE(fs::exists(o.out + ".resume"));
  EXPECT_GT(fs::file_size(o.curves_png), 1000u);
  EXPECT_NE(r.json().find("\"best\":{\"samples\":16"), std::string::npos) << r.json();

  const cp::Predictor a = cp::Predictor::load(o.out), b = cp::Predictor::load(o.out);
  EXPECT_EQ(a.config().kind, cp::ModelKind::Catf);
  EXPECT_EQ(a.config().d_model, 16);
  const nlohmann::json info = nlohmann::json::parse(a.info().trained);
  EXPECT_EQ(info["data"].get<std::string>(), data.description);
  EXPECT_EQ(info["train_samples"].get<std::size_t>(), data.train.count);
  const cp::Features f = catf::test::arc_features(a.feature_spec(), 5, 9);
  const auto fa = a.predict(f), fb = b.predict(f);
  ASSERT_EQ(fa.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(fa[i].confidences, fb[i].confidences);
    for (std::size_t j = 0; j < fa[i].xy.size(); ++j) EXPECT_EQ(fa[i].xy[j], fb[i].xy[j]);
  }
  // The header alone.
  EXPECT_EQ(cp::read_model_info(o.out).config.future, 10);
  // The best model file has no training state: it cannot be resumed from.
  cp::TrainOptions bad = o;
  bad.out = (dir / "m2.catf").string();
  fs::copy_file(o.out, bad.out + ".resume");
  bad.resume = true;
  EXPECT_THROW(cp::train(make_data(o.model, w), bad), cp::PredictorError);
  fs::remove_all(dir);
}

TEST(PredictorTraining, ADivergedRunWritesNoModelAndSaysSo) {
  const World w;
  const fs::path dir = catf::test::temp_dir("pred_diverged");
  cp::TrainOptions o = tiny_run(dir, "m.catf", 1);
  o.learning_rate = 1e30;  // the loss goes to NaN at once
  o.warmup_epochs = 0;
  catf::test::write_text(o.out, "an older model\n");
  catf::test::expect_error<cp::PredictorError>([&] { cp::train(make_data(o.model, w), o); },
                                                {"m.catf: not written", "no epoch reached a finite validation minADE"});
  EXPECT_EQ(catf::test::read_text(o.out), "an older model\n");  // left as it was, and not reported as the result
  fs::remove_all(dir);
}

TEST(PredictorTraining, SameSeedSameModelAndResumeContinuesExactly) {
  const World w;
  const fs::path dir = catf::test::temp_dir("pred_resume");
  cp::TrainOptions o;
  o.model = catf::test::tiny_config(cp::ModelKind::Tf);
  o.model.offroad_loss = true;  // eq. 9 with both terms
  o.epochs = 2;
  o.seed = 5;
  const cp::TrainData data = make_data(o.model, w);
  expect_seeded_repeatability(o, data, dir, 6);
  // One epoch, an interruption in the second, then --resume: the same as two epochs straight.
  o.seed = 5;
  o.out = (dir / "d.catf").string();
  int batches = 0;
  o.interrupted = [&] { return ++batches > 6 + 3; };  // 48 samples / batch 8 = 6 batches per epoch
  const cp::TrainReport cut = cp::train(data, o);
  EXPECT_TRUE(cut.interrupted);
  EXPECT_EQ(cut.last_epoch, 1);
  o.interrupted = nullptr;
  o.resume = true;
  const cp::TrainReport resumed = cp::train(data, o);
  EXPECT_TRUE(resumed.resumed);
  EXPECT_EQ(resumed.epochs_run, 1);
  EXPECT_EQ(resumed.history.size(), 2u);
  EXPECT_TRUE(same_weights(dir / "a.catf.resume", dir / "d.catf.resume"));
  fs::remove_all(dir);
}

TEST(PredictorTraining, AResumedRunKeepsItsScheduleAndRefusesAnother) {
  const World w;
  const fs::path dir = catf::test::temp_dir("pred_resume_schedule");
  cp::TrainOptions o;
  o.model = catf::test::tiny_config(cp::ModelKind::Tf);  // its warm-up: 0 epochs
  o.epochs = 2;
  o.seed = 3;
  o.warmup_epochs = 1;
  o.learning_rate = 2e-3;
  const cp::TrainData data = make_data(o.model, w);
  o.out = (dir / "straight.catf").string();
  cp::train(data, o);
  // Interrupted in the second epoch, resumed without the schedule's flags: it keeps the run's
  // warm-up and learning rate, not the model's.
  o.out = (dir / "cut.catf").string();
  int batches = 0;
  o.interrupted = [&] { return ++batches > 6 + 2; };
  ASSERT_TRUE(cp::train(data, o).interrupted);
  o.interrupted = nullptr;
  o.resume = true;
  cp::TrainOptions again = o;
  again.warmup_epochs = 2;
  catf::test::expect_error<cp::PredictorError>([&] { cp::train(data, again); }, {"cut.catf.resume", "--warmup-epochs 2", "differs"});
  again = o;
  again.batch = 16;
  EXPECT_THROW(cp::train(data, again), cp::PredictorError);
  o.warmup_epochs = -1;
  o.learning_rate = 0.0;
  cp::train(data, o);
  EXPECT_TRUE(same_weights(dir / "straight.catf.resume", dir / "cut.catf.resume"));
  fs::remove_all(dir);
}

namespace {

// A tiny TF with the off-road loss, deterministic per sample (no dropout, whole histories: each
// data-parallel copy would cut its own share's), and the first nine samples of its world.
cp::ModelConfig offroad_tf() {
  cp::ModelConfig c = catf::test::tiny_config(cp::ModelKind::Tf);
  c.dropout = 0.0;
  c.partial_history = 0.0;
  c.offroad_loss = true;
  return c;
}
const std::vector<std::size_t> kNineRows = {0, 1, 2, 3, 4, 5, 6, 7, 8};

// A network of `c` (seed 3, training mode) and its loss on nine samples of the world.
struct NineSamples {
  NineSamples(const cp::ModelConfig& c, const World& w) : data(make_data(c, w, 9)), sdfs{w.sdf.get()} {
    torch::manual_seed(3);
    net = catf::predictor::internal::make_net(c);
    net->train();
    loss = catf::predictor::internal::compute_loss(*net, batch(), sdfs);
  }
  catf::predictor::internal::Batch batch() { return builder.build(data.train, kNineRows.data(), kNineRows.size(), true); }
  cp::TrainData data;
  std::vector<const catf::feasibility::SignedDistanceField*> sdfs;
  catf::predictor::internal::BatchBuilder builder;
  std::shared_ptr<catf::predictor::internal::NetImpl> net;
  catf::predictor::internal::LossTerms loss;
};

}  // namespace

TEST(PredictorTraining, AFixedOffroadWeightReplacesEq9) {
  // offroad_weight > 0: L = L_c + w L_o exactly, and eq. 9's sigmas get no gradient.
  namespace ci = catf::predictor::internal;
  const World w;
  cp::ModelConfig c = offroad_tf();
  c.offroad_weight = 50.0;
  NineSamples nine(c, w);
  const ci::LossTerms& t = nine.loss;
  EXPECT_GT(t.offroad.item<double>(), 0.0);  // the tiny world's untrained hypotheses leave the road
  EXPECT_NEAR(t.total.item<double>(), t.nll.item<double>() + 50.0 * t.offroad.item<double>(), 1e-4 * t.total.item<double>());
  t.total.backward();
  EXPECT_FALSE(nine.net->log_sigma.grad().defined());
  c.offroad_loss = false;
  auto plain = ci::make_net(c);
  const ci::LossTerms n = ci::compute_loss(*plain, nine.batch(), nine.sdfs);
  EXPECT_DOUBLE_EQ(n.total.item<double>(), n.nll.item<double>());
  // The weights a model reports are the ones in effect: fixed {1, w}, else eq. 9's (1 untrained).
  EXPECT_EQ(cp::Predictor::untrained(c, 1).loss_weights(), (std::vector<double>{1.0, 50.0}));
  c.offroad_weight = 0.0;
  EXPECT_EQ(cp::Predictor::untrained(c, 1).loss_weights(), (std::vector<double>{1.0, 1.0}));
  EXPECT_TRUE(cp::Predictor::untrained(catf::test::tiny_config(cp::ModelKind::Mtp), 1).loss_weights().empty());
  c.offroad_weight = -1.0;
  EXPECT_THROW(cp::validate(c), cp::PredictorError);
}

TEST(PredictorTraining, DataParallelCopiesGiveTheWholeBatchsGradient) {
  // Two or three copies on their own threads, each on its share of a batch: the summed gradient is
  // that of one network on the whole batch (float summation order aside); the loss likewise.
  namespace ci = catf::predictor::internal;
  const World w;
  NineSamples nine(offroad_tf(), w);
  const std::shared_ptr<ci::NetImpl>& net = nine.net;
  const ci::LossTerms& whole = nine.loss;
  const std::vector<std::size_t>& rows = kNineRows;
  whole.total.backward();
  std::vector<torch::Tensor> want;
  for (const auto& p : net->parameters()) want.push_back(p.grad().clone());
  for (int copies : {2, 3}) {
    net->zero_grad();
    ci::Replicas replicas(net, copies);
    replicas.train(true);
    const ci::StepLoss got = replicas.forward_backward(nine.data.train, rows.data(), rows.size(), nine.sdfs, 1);
    EXPECT_NEAR(got.total, whole.total.item<double>(), 1e-4 * std::fabs(got.total));
    EXPECT_NEAR(got.offroad, whole.offroad.item<double>(), 1e-5);
    const auto params = net->parameters();
    for (std::size_t i = 0; i < params.size(); ++i) {
      const double scale = want[i].abs().max().item<double>() + 1e-6;
      EXPECT_LT((params[i].grad() - want[i]).abs().max().item<double>(), 1e-4 * scale + 1e-7) << "parameter " << i;
    }
  }
}

TEST(PredictorTraining, DataParallelTrainingWithDropoutRepeatsExactly) {
  const World w;
  const fs::path dir = catf::test::temp_dir("pred_replicas");
  cp::TrainOptions o;
  o.model = catf::test::tiny_config(cp::ModelKind::Tf);
  o.model.dropout = 0.2;
  o.epochs = 2;
  o.seed = 9;
  o.replicas = 2;
  expect_seeded_repeatability(o, make_data(o.model, w), dir, 10);
  fs::remove_all(dir);
}

TEST(PredictorTraining, InitStartsFromAnotherModelsWeights) {
  const World w;
  const fs::path dir = catf::test::temp_dir("pred_init");
  cp::TrainOptions o;
  o.model = catf::test::tiny_config(cp::ModelKind::Tf);
  o.epochs = 1;
  o.seed = 5;
  const cp::TrainData data = make_data(o.model, w);
  o.out = (dir / "pre.catf").string();
  cp::train(data, o);
  // With a vanishing learning rate the fine-tuned weights stay the initial model's; from a random
  // start (another seed) they are far from them.
  cp::TrainOptions fine = o;
  fine.seed = 9;
  fine.learning_rate = 1e-30;
  fine.init = (dir / "pre.catf.resume").string();
  fine.out = (dir / "fine.catf").string();
  cp::train(data, fine);
  EXPECT_LT(weight_difference(dir / "pre.catf.resume", dir / "fine.catf.resume"), 1e-20);
  fine.init.clear();
  fine.out = (dir / "random.catf").string();
  cp::train(data, fine);
  EXPECT_GT(weight_difference(dir / "pre.catf.resume", dir / "random.catf.resume"), 1e-3);
  // Another kind, or another architecture of the same kind, is refused with the file's name.
  const auto expect_error = [&](cp::TrainOptions bad, const std::string& words) {
    bad.init = (dir / "pre.catf").string();
    bad.out = (dir / "bad.catf").string();
    catf::test::expect_error<cp::PredictorError>([&] { cp::train(make_data(bad.model, w), bad); }, {words, "pre.catf"});
  };
  cp::TrainOptions other_kind = o;
  other_kind.model = catf::test::tiny_config(cp::ModelKind::Catf);
  expect_error(other_kind, "cannot initialise");
  cp::TrainOptions wider = o;
  wider.model.d_model = 24;
  wider.model.ffn = 48;
  expect_error(wider, "do not fit");
  fs::remove_all(dir);
}

TEST(PredictorTraining, CorruptedAndTruncatedModelFilesAreRefused) {
  const World w;
  const fs::path dir = catf::test::temp_dir("pred_corrupt");
  cp::TrainOptions o;
  o.model = catf::test::tiny_config(cp::ModelKind::Mtp);
  o.epochs = 1;
  o.out = (dir / "m.catf").string();
  cp::train(make_data(o.model, w, 16), o);
  const std::string good = catf::test::read_text(o.out);
  const auto expect_error = [&](const std::string& bytes, const std::string& words) {
    const fs::path p = dir / "bad.catf";
    catf::test::write_text(p, bytes);
    catf::test::expect_error<cp::PredictorError>([&] { cp::Predictor::load(p.string()); }, {words, "bad.catf"});
  };
  expect_error(good.substr(0, good.size() / 2), "truncated");
  std::string flipped = good;
  flipped[flipped.size() / 2] ^= 0x40;
  expect_error(flipped, "checksum");
  expect_error("CATFGRID" + good.substr(8), "magic");
  expect_error("", "too short");
  std::string version = good;
  version[8] = 7;
  expect_error(version, "version 7");
  EXPECT_THROW(cp::Predictor::load((dir / "missing.catf").string()), cp::PredictorError);
  // A device is refused by its first bytes, not after reading up to the 4 GiB limit.
  catf::test::expect_error<cp::PredictorError>([&] { cp::Predictor::load("/dev/zero"); }, {"/dev/zero", "bad magic"});
  EXPECT_NO_THROW(cp::Predictor::load(o.out));
  // A configuration that asks for 200 M weights (within validate's bound) in a file of a few
  // kilobytes is refused before the network is built, not after gigabytes of initialisation.
  ci::CheckpointFile forged = ci::read_checkpoint(o.out);
  cp::ModelConfig big = catf::test::tiny_config(cp::ModelKind::Catf);
  big.d_model = 2048, big.heads = 8, big.layers = 12, big.ffn = 256;
  forged.config = cp::to_text(big);
  const std::string forged_path = (dir / "forged.catf").string();
  ci::write_checkpoint(forged_path, forged);
  catf::test::expect_error<cp::PredictorError>([&] { cp::Predictor::load(forged_path); },
                                               {"forged.catf", "needs at least 213909504 weights", "bytes of weights"});
  // A resume file whose training state was edited (its checksum made to match) is refused
  // naming the value, not read as 0.
  ci::CheckpointFile resume = ci::decode_checkpoint(catf::test::read_text(o.out + ".resume"), "m.catf.resume");
  const std::size_t at = resume.state.find("\"step\":");  // the state is JSON (resume_state.h)
  ASSERT_NE(at, std::string::npos);
  resume.state.replace(at + 7, resume.state.find(',', at) - (at + 7), "\"x\"");
  catf::test::write_text(o.out + ".resume", ci::encode_checkpoint(resume));
  cp::TrainOptions again = o;
  again.resume = true;
  again.epochs = 2;
  catf::test::expect_error<cp::PredictorError>([&] { cp::train(make_data(o.model, w, 16), again); },
                                               {"m.catf.resume", "'step'"});
  fs::remove_all(dir);
}

TEST(PredictorTraining, AResumeWhoseOptimiserIsAnotherModelsIsRefused) {
  const World w;
  const fs::path dir = catf::test::temp_dir("pred_resume_optimiser");
  cp::TrainOptions a = tiny_run(dir, "a.catf", 1), b = tiny_run(dir, "b.catf", 1);
  b.model.d_model = 32;
  cp::train(make_data(a.model, w, 16), a);
  cp::train(make_data(b.model, w, 16), b);
  ci::CheckpointFile resume = ci::decode_checkpoint(catf::test::read_text(a.out + ".resume"), "a");
  resume.optimizer = ci::decode_checkpoint(catf::test::read_text(b.out + ".resume"), "b").optimizer;
  catf::test::write_text(a.out + ".resume", ci::encode_checkpoint(resume));
  a.resume = true;
  a.epochs = 2;
  catf::test::expect_error<cp::PredictorError>([&] { cp::train(make_data(a.model, w, 16), a); },
                                               {"a.catf.resume", "cannot restore the optimiser"});
  fs::remove_all(dir);
}

TEST(PredictorTraining, OffroadLossPullsHypothesesOntoTheRoad) {
  // Drivable: y <= 0.3 only; the arcs that curve left leave it. Without the off-road term the
  // hypotheses follow them off the road; with it they leave it less often (training samples).
  catf::map::DrivableMap map;
  catf::map::Polygon road;
  road.outer = {{-500, -500}, {500, -500}, {500, 0.3}, {-500, 0.3}};
  catf::map::add_polygon(map, road);
  const catf::map::GridIndex index = catf::map::GridIndex::build(map);
  catf::feasibility::SdfOptions so;
  so.resolution = 0.25;
  const auto sdf = catf::feasibility::SignedDistanceField::build(index, so);
  cp::ModelConfig c = catf::test::tiny_config(cp::ModelKind::Tf);
  cp::TrainData d;
  d.train = catf::test::arc_features(cp::FeatureSpec::of(c, true), 64, 31);
  for (std::size_t i = 0; i < d.train.count; ++i) {
    d.train.pose[3 * i] = 0.0;
    d.train.pose[3 * i + 1] = 0.0;
    d.train.pose[3 * i + 2] = 0.0;  // every agent at the origin heading +x
  }
  d.val = d.train;
  d.maps.push_back({&index, &sdf});
  const fs::path dir = catf::test::temp_dir("pred_offroad");
  double rate[2];
  for (int with = 0; with < 2; ++with) {
    cp::TrainOptions o;
    o.model = c;
    o.model.offroad_loss = with == 1;
    o.model.offroad_margin = 0.5;
    o.epochs = 30;
    o.learning_rate = 3e-3;
    o.out = (dir / ("m" + std::to_string(with) + ".catf")).string();
    const cp::TrainReport r = cp::train(d, o);
    rate[with] = r.history.back().val.offroad(3);
    if (with) EXPECT_GT(r.history.back().train_offroad, 0.0);
  }
  EXPECT_LT(rate[1], rate[0]) << "off-road rate with the loss " << rate[1] << ", without " << rate[0];
  fs::remove_all(dir);
}

TEST(PredictorTraining, AWeightByReferenceTrainsAsCopiesDid) {
  const World w;
  const fs::path dir = catf::test::temp_dir("pred_visits");
  cp::TrainOptions o = tiny_run(dir, "copies.catf", 1);
  cp::TrainData copies = make_data(o.model, w, 24);
  cp::TrainData visits = copies;
  copies.train.append(visits.train);  // weight=2 as copies
  for (int c = 0; c < 2; ++c)
    for (std::size_t r = 0; r < visits.train.count; ++r) visits.train_visits.push_back(r);
  const cp::TrainReport a = cp::train(copies, o);
  o.out = (dir / "visits.catf").string();
  const cp::TrainReport b = cp::train(visits, o);
  EXPECT_EQ(a.train_samples, 48u);
  EXPECT_EQ(b.train_samples, a.train_samples);
  EXPECT_TRUE(same_weights(dir / "copies.catf.resume", dir / "visits.catf.resume"));
  visits.train_visits.push_back(visits.train.count);
  catf::test::expect_error<cp::PredictorError>([&] { cp::train(visits, o); }, {"visit names sample 24 of 24"});
  fs::remove_all(dir);
}
