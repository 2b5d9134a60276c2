#include "benchmark_cases.h"

#include <cmath>
#include <map>

#include "catf/dataset/readers.h"
#include "catf/feasibility/interpret.h"
#include "catf/feasibility/metrics.h"

namespace catf::cli {
namespace {

// The case recordings of the corpus's files, by the scene id their samples carry.
std::map<std::string, dataset::Recording> case_recordings(const predictor::Corpus& corpus) {
  std::map<std::string, dataset::Recording> out;
  for (std::size_t i = 0; i < corpus.files().size(); ++i) {
    std::vector<dataset::Recording> recs = dataset::read_tracks(corpus.files()[i].tracks);
    for (dataset::Recording& r : recs)
      if (r.present_frame >= 0) out.emplace(corpus.scene_id(i, r.scene_id, recs.size()), std::move(r));
  }
  return out;
}

}  // namespace

void benchmark_json(json::Writer& out, const predictor::SampleSource& data, const predictor::Features& f,
                    const feasibility::Predictions& p) {
  bool any = false;  // reading the files again only when a scene looks like a case
  for (const std::string& s : f.scene_id) any = any || !feasibility::case_of_scene(s).empty();
  const auto* corpus = dynamic_cast<const predictor::Corpus*>(&data);  // towns hold no cases
  if (!any || !corpus) return;
  const std::map<std::string, dataset::Recording> cases = case_recordings(*corpus);
  const std::size_t ks[] = {1, 3, 6};
  double misses[3] = {0, 0, 0}, n = 0;
  std::vector<std::size_t> top;
  for (std::size_t i = 0; i < f.count && i < p.agents.size(); ++i) {
    const auto it = cases.find(f.scene_id[i]);
    if (it == cases.end()) continue;
    const dataset::Recording& rec = it->second;
    const long track = rec.find_track(f.agent_id[i]);
    const feasibility::AgentPrediction& a = p.agents[i];
    if (track < 0 || a.steps == 0) continue;
    const dataset::AgentState* end = rec.tracks[static_cast<std::size_t>(track)].at(rec.present_frame + static_cast<std::int64_t>(a.steps));
    if (!end) continue;  // the truth does not reach the last frame evaluated
    n += 1;
    for (int k = 0; k < 3; ++k) {
      feasibility::most_confident(a, ks[k], top);
      bool hit = false;
      for (std::size_t h : top)
        hit = hit || !feasibility::benchmark_miss(p.hypothesis(i, h)[a.steps - 1], {end->x, end->y}, end->heading,
                                                  std::hypot(end->vx, end->vy));
      misses[k] += hit ? 0.0 : 1.0;
    }
  }
  if (n == 0) return;
  out.field("benchmark_agents", static_cast<std::size_t>(n));
  for (int k = 0; k < 3; ++k) out.field("MR_" + std::to_string(ks[k]), misses[k] / n);
}

}  // namespace catf::cli
