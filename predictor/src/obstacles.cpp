#include "obstacles.h"

#include <map>
#include <string>

#include "catf/dataset/feasibility_inputs.h"

namespace catf::predictor::internal {

namespace {

// The recording part of a sample's name: before its "@FRAME".
std::string recording_of(const std::string& scene) {
  const std::size_t at = scene.rfind('@');
  return at == std::string::npos ? scene : scene.substr(0, at);
}

}  // namespace

std::vector<feasibility::StationaryAgents> stationary_scenes(const SampleSource& source,
                                                             const feasibility::Predictions& predictions,
                                                             const std::vector<const map::GridIndex*>& maps,
                                                             std::vector<feasibility::AgentAtT>& agents) {
  std::vector<feasibility::StationaryAgents> scenes(1);  // scene 0: none
  std::map<std::string, std::vector<std::size_t>> by_recording;
  for (std::size_t a = 0; a < predictions.agents.size(); ++a) {
    by_recording[recording_of(predictions.agents[a].scene_id)].push_back(a);
    agents[a].scene = 0;
    agents[a].skip.clear();
  }
  const auto wanted = [&](const std::string& scene) {
    if (by_recording.count(scene)) return true;
    const auto it = by_recording.lower_bound(scene + "/");
    return it != by_recording.end() && it->first.rfind(scene + "/", 0) == 0;
  };
  source.visit_recordings(wanted, [&](std::uint16_t map_id, const std::string& scene,
                                      const std::vector<dataset::Recording>& recordings) {
    // This file's agents: named SCENE@FRAME, or SCENE/RECORDING@FRAME in a file of several
    // recordings, which feasibility_inputs knows by RECORDING.
    std::vector<std::size_t> rows;
    std::vector<feasibility::AgentPrediction> subset;
    const auto take = [&](const std::vector<std::size_t>& agents_of, std::size_t strip) {
      for (std::size_t a : agents_of) {
        rows.push_back(a);
        subset.push_back(predictions.agents[a]);
        subset.back().scene_id = subset.back().scene_id.substr(strip);
      }
    };
    if (const auto it = by_recording.find(scene); it != by_recording.end()) take(it->second, 0);
    const std::string inner = scene + "/";
    for (auto it = by_recording.lower_bound(inner); it != by_recording.end() && it->first.rfind(inner, 0) == 0; ++it)
      take(it->second, inner.size());
    if (rows.empty()) return;
    const feasibility::PredictionsView view(subset, predictions.waypoints, predictions.source);
    const dataset::FeasibilityInputs in =
        dataset::feasibility_inputs(view, recordings, std::nullopt, map_id < maps.size() ? maps[map_id] : nullptr);
    const std::size_t first = scenes.size();
    for (std::size_t i = 0; i < rows.size(); ++i)
      if (in.agents[i].known) {
        agents[rows[i]] = in.agents[i];
        agents[rows[i]].scene += first;
      }
    scenes.insert(scenes.end(), in.scenes.begin(), in.scenes.end());
  });
  return scenes;
}

}  // namespace catf::predictor::internal
