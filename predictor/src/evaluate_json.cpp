// The evaluation's JSON: training's summary and catf eval's report (docs/cli.md, "--json lines").
#include "catf/predictor/evaluate.h"

namespace catf::predictor {

void Metrics::json(catf::json::Writer& out) const {
  out.begin_object();
  feasibility::evaluation_json(out, evaluation, samples);
  out.field("offroad_exact", offroad_exact).field("offroad_count", offroad_count).end_object();
}

std::string Metrics::json() const {
  catf::json::Writer out;
  json(out);
  return out.take();
}

void Metrics::report_json(catf::json::Writer& out) const {
  feasibility::evaluation_json(out, evaluation, samples);
  const std::pair<const char*, const GroupMetrics*> groups[] = {{"moving", &agents.moving},
                                                                {"parked", &agents.parked},
                                                                {"parked_off_map", &agents.parked_off_map},
                                                                {"moving_off_map", &agents.moving_off_map}};
  for (const auto& [name, g] : groups) {
    const std::string n = name;
    out.field(n + "_samples", g->samples);
    const std::pair<const char*, double> values[] = {
        {"minADE_1", g->min_ade_1}, {"minADE_6", g->min_ade_6}, {"minFDE_1", g->min_fde_1}, {"minFDE_6", g->min_fde_6},
        {"offroad_rate_3", g->offroad_rate_3}, {"stay_rate", g->stay_rate}, {"drift_m", g->drift_m}};
    for (const auto& [key, v] : values) out.field(n + "_" + key, v);
  }
  out.field("confidence_ece", agents.confidence_ece).key("confidence_reliability").begin_array();
  for (const ReliabilityBin& r : agents.reliability)
    out.begin_object().field("samples", r.samples).field("confidence", r.confidence).field("closest", r.closest).end_object();
  out.end_array();
  for (const feasibility::FeasibilityRate& r : kinematics.rates)
    out.field("kinematic_rate_" + std::to_string(r.k), r.kinematic_rate);
  for (const feasibility::FeasibilityRate& r : kinematics.rates) {
    out.key("collision_rate_" + std::to_string(r.k));
    collisions_checked ? out.value(r.collision_rate) : out.null();
  }
  feasibility::plausibility_json(out, plausible);
}

}  // namespace catf::predictor
