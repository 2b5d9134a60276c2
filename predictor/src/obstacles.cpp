#include "obstacles.h"

#include <map>
#include <optional>
#include <string>

#include "catf/dataset/feasibility_inputs.h"
#include "catf/predictor/predictor.h"

namespace catf::predictor {

namespace {

// catf feasibility's view (dataset::feasibility_inputs) of the agents `named` (scene ids
// RECORDING@FRAME, the file's frame), rows[i] the agent of named[i] in `agents`: each one a
// track matches replaces its entry there, its scene appended to `scenes`.
void merge_tracks(const std::vector<std::size_t>& rows, const std::vector<feasibility::AgentPrediction>& named,
                  const std::vector<dataset::Recording>& recordings, const map::GridIndex* index,
                  std::vector<feasibility::AgentAtT>& agents, std::vector<feasibility::StationaryAgents>& scenes) {
  if (rows.empty()) return;
  const feasibility::PredictionsView view(named, feasibility::Span<map::Point>(), "samples");
  const dataset::FeasibilityInputs in = dataset::feasibility_inputs(view, recordings, std::nullopt, index);
  const std::size_t first = scenes.size();
  for (std::size_t i = 0; i < rows.size(); ++i)
    if (in.agents[i].known) {
      agents[rows[i]] = in.agents[i];
      agents[rows[i]].scene += first;
    }
  scenes.insert(scenes.end(), in.scenes.begin(), in.scenes.end());
}

}  // namespace

AgentsAndObstacles agents_with_obstacles(const Features& features, const std::vector<dataset::Recording>& recordings,
                                         const map::GridIndex* index) {
  AgentsAndObstacles out{agents_at_t(features), std::vector<feasibility::StationaryAgents>(1)};  // scene 0: none
  std::vector<std::size_t> rows(features.count);
  std::vector<feasibility::AgentPrediction> named(features.count);
  for (std::size_t i = 0; i < features.count; ++i) {
    rows[i] = i;
    named[i].scene_id = features.scene_id[i] + "@" + std::to_string(features.frame_id[i]);
    named[i].agent_id = features.agent_id[i];
  }
  merge_tracks(rows, named, recordings, index, out.agents, out.scenes);
  return out;
}

namespace internal {

std::vector<feasibility::StationaryAgents> stationary_scenes(const SampleSource& source,
                                                             const feasibility::Predictions& predictions,
                                                             const std::vector<const map::GridIndex*>& maps,
                                                             std::vector<feasibility::AgentAtT>& agents) {
  std::vector<feasibility::StationaryAgents> scenes(1);  // scene 0: none
  // The agents by their sample's recording (the name before "@FRAME").
  std::map<std::string, std::vector<std::size_t>> by_recording;
  for (std::size_t a = 0; a < predictions.agents.size(); ++a) {
    const std::string& name = predictions.agents[a].scene_id;
    const std::optional<dataset::SceneFrame> at = dataset::split_scene_frame(name);
    by_recording[at ? at->recording : name].push_back(a);
  }
  // A file's agents: named SCENE@FRAME, or SCENE/RECORDING@FRAME in a file of several recordings,
  // which feasibility_inputs knows by RECORDING: each with how much of its name to strip.
  using Group = std::pair<const std::vector<std::size_t>*, std::size_t>;
  const auto groups_of = [&](const std::string& scene) {
    std::vector<Group> out;
    if (const auto it = by_recording.find(scene); it != by_recording.end()) out.push_back({&it->second, 0});
    const std::string inner = scene + "/";
    for (auto it = by_recording.lower_bound(inner); it != by_recording.end() && it->first.rfind(inner, 0) == 0; ++it)
      out.push_back({&it->second, inner.size()});
    return out;
  };
  const auto wanted = [&](const std::string& scene) { return !groups_of(scene).empty(); };
  source.visit_recordings(wanted, [&](std::uint16_t map_id, const std::string& scene,
                                      const std::vector<dataset::Recording>& recordings) {
    std::vector<std::size_t> rows;
    std::vector<feasibility::AgentPrediction> named;
    for (const auto& [agents_of, strip] : groups_of(scene))
      for (std::size_t a : *agents_of) {
        rows.push_back(a);
        named.push_back(predictions.agents[a]);
        named.back().scene_id = named.back().scene_id.substr(strip);
      }
    merge_tracks(rows, named, recordings, map_id < maps.size() ? maps[map_id] : nullptr, agents, scenes);
  });
  return scenes;
}

}  // namespace internal

}  // namespace catf::predictor
