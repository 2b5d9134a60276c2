// Embedding the predictor: load a model (a file, "default" for the bundled one, or "cv"), a map
// and tracks, predict every agent that has enough history at one frame, and print each agent's
// most confident hypothesis' end point.
//   embed_predict MODEL|default|cv MAP TRACKS FRAME
#include <catf/dataset/readers.h>
#include <catf/map/grid_index.h>
#include <catf/map/load.h>
#include <catf/predictor/features.h>
#include <catf/predictor/predictor.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: embed_predict MODEL|default|cv MAP TRACKS FRAME\n");
    return 2;
  }
  try {
    namespace cp = catf::predictor;
    cp::tune_allocator();
    cp::set_threads(1);
    const std::string name = argv[1];
    const cp::Predictor model = name == "cv"        ? cp::Predictor::constant_velocity()
                                : name == "default" ? cp::Predictor::load_default()
                                                    : cp::Predictor::load(name);
    const catf::map::DrivableMap map = catf::map::load_map(argv[2]);
    const catf::map::GridIndex index = catf::map::GridIndex::build(map);
    const std::vector<catf::dataset::Recording> recordings = catf::dataset::read_tracks(argv[3]);
    const std::int64_t frame = std::atoll(argv[4]) - recordings.at(0).first_frame_id;

    // Features of every agent with enough history at the frame (rasters rendered if the model reads them).
    const cp::MapContext context(&map, index, model.feature_spec());
    cp::Features features(model.feature_spec());
    cp::append_features(features, recordings, cp::agents_at_frame(recordings[0], 0, frame, model.feature_spec()),
                        context, 0);

    // One call for all agents; the forecasts are in map coordinates.
    for (const cp::AgentForecast& a : model.predict(features)) {
      std::size_t best = 0;
      for (std::size_t k = 1; k < a.hypotheses(); ++k)
        if (a.confidences[k] > a.confidences[best]) best = k;
      const catf::map::Point& end = a.xy[best * a.steps + a.steps - 1];
      std::printf("%s,%.3f,%.3f,%.3f\n", a.agent_id.c_str(), a.confidences[best], end.x, end.y);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "embed_predict: %s\n", e.what());
    return 1;
  }
  return 0;
}
