// Model configurations: what calibration may set, and a file's configuration checked before a network is built.
#include <gtest/gtest.h>

#include <string>

#include "catf/predictor/config.h"
#include "catf/predictor/predictor.h"
#include "nn/net.h"
#include "predictor/predictor_test_support.h"
#include "test_support.h"

namespace cp = catf::predictor;
namespace ci = catf::predictor::internal;
using torch::Tensor;

TEST(PredictorConfig, CalibrationSettingsAreOneKeyALine) {
  const cp::ModelConfig c = catf::test::tiny_config(cp::ModelKind::Catf);
  EXPECT_DOUBLE_EQ(cp::with_selection(c, {"merge_radius=3.5"}).merge_radius, 3.5);
  EXPECT_THROW(cp::with_selection(c, {"dropout=0.5"}), cp::PredictorError);
  // A line break would carry another key past the list of what calibration may set.
  EXPECT_THROW(cp::with_selection(c, {"merge_radius=2\ndropout=0.5"}), cp::PredictorError);
  EXPECT_THROW(cp::with_selection(c, {"merge_radius=2\rdropout=0.5"}), cp::PredictorError);
}

TEST(PredictorConfig, AFilesConfigurationIsCheckedBeforeANetworkIsBuilt) {
  cp::ModelConfig c = catf::test::tiny_config(cp::ModelKind::Catf);
  std::string text = cp::to_text(c);
  const auto with = [&](const std::string& key, const std::string& value) {
    std::string t = text;
    const std::size_t at = t.find("\n" + key + "=") + 1;
    t.replace(at, t.find('\n', at) - at, key + "=" + value);
    return t;
  };
  catf::test::expect_error<cp::PredictorError>([&] { cp::config_from_text(with("history", "4294967306"), "m.catf"); },
                                                {"m.catf", "history '4294967306' is out of range"});
  // 48 layers of d_model 4096 and ffn 65536: 2.9 x 10^10 weights, refused before any is allocated.
  c.layers = 48;
  c.d_model = 4096;
  c.heads = 8;
  c.ffn = 65536;
  catf::test::expect_error<cp::PredictorError>([&] { ci::make_net(c); }, {"at most 2^30 weights"});
  c = catf::test::tiny_config(cp::ModelKind::Mtp);
  c.mtp_hidden = 2000000000;
  catf::test::expect_error<cp::PredictorError>([&] { ci::make_net(c); }, {"mtp_hidden must be at most 65536"});
  c = catf::test::tiny_config(cp::ModelKind::Mtp);
  c.activation = "a\"b";
  catf::test::expect_error<cp::PredictorError>([&] { cp::validate(c); }, {"is not a name"});
  c.activation = "relu";
  EXPECT_NO_THROW(cp::validate(c));
  const std::string json = cp::to_json(c);
  EXPECT_NE(json.find("\"activation\":\"relu\""), std::string::npos) << json;
}
