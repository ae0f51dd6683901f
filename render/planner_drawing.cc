// Conversions from planner types to drawings.
#include "render/planner_drawing.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace aplnav::render {

RuleDrawing rule_drawing(const planner::Rule& rule) {
  RuleDrawing d;
  d.id = rule.id;
  d.polygon = rule.polygon;
  d.direction = rule.direction;
  switch (rule.type) {
    case planner::RuleType::kOneWayRoad: d.kind = RuleKind::kOneWayRoad; break;
    case planner::RuleType::kTwoWayRoad: d.kind = RuleKind::kTwoWayRoad; break;
    case planner::RuleType::kSpeedLimit: d.kind = RuleKind::kSpeedLimit; break;
    case planner::RuleType::kAvoid: d.kind = RuleKind::kAvoid; break;
  }
  return d;
}

std::vector<RuleDrawing> rule_drawings(const planner::RuleSet& rules) {
  std::vector<RuleDrawing> out;
  for (const planner::Rule& r : rules.rules) out.push_back(rule_drawing(r));
  return out;
}

PathDrawing path_drawing(const planner::LatticeGraph& graph, const planner::ConstraintSet& constraints,
                         const planner::Path& path, const std::string& name) {
  PathDrawing d;
  d.name = name;
  d.duration_s = path.time_s;
  for (const int v : path.vertices) d.points.push_back(graph.position(v));
  for (const int k : path.violated) {
    const std::string& id = constraints[k].rule_id;
    if (std::find(d.violated.begin(), d.violated.end(), id) == d.violated.end()) d.violated.push_back(id);
  }
  return d;
}

std::vector<double> rule_strengths(const planner::ConstraintSet& constraints, int num_rules,
                                   std::span<const double> w_initial, std::span<const double> w_final,
                                   double reference_s) {
  const auto d = static_cast<std::size_t>(constraints.size());
  if (w_initial.size() != d || w_final.size() != d) {
    throw std::invalid_argument("rule strengths: " + std::to_string(d) + " constraints but " +
                                std::to_string(w_initial.size()) + " initial and " + std::to_string(w_final.size()) +
                                " final weights");
  }
  // mean over each rule's constraints of the importance left
  std::vector<double> sum(static_cast<std::size_t>(num_rules), 0.0);
  std::vector<int> count(static_cast<std::size_t>(num_rules), 0);
  for (std::size_t k = 0; k < d; ++k) {
    const int rule = constraints[static_cast<int>(k)].rule;
    if (rule < 0 || rule >= num_rules) continue;
    const double ref = std::min(std::abs(w_initial[k]), reference_s);
    const double left = ref > 0 ? std::min(std::abs(w_final[k]), ref) / ref : 1.0;
    sum[static_cast<std::size_t>(rule)] += left;
    ++count[static_cast<std::size_t>(rule)];
  }
  std::vector<double> out(static_cast<std::size_t>(num_rules), 1.0);
  for (std::size_t r = 0; r < out.size(); ++r) {
    if (count[r]) out[r] = sum[r] / count[r];
  }
  return out;
}

double map_crossing_time_s(const planner::LatticeGraph& graph) {
  return (graph.map_max() - graph.map_min()).norm() / graph.options().v_max_mps;
}

std::vector<sim::Overlay> rule_floor_overlays(const planner::RuleSet& rules) {
  std::vector<sim::Overlay> out;
  for (const planner::Rule& r : rules.rules) {
    sim::Overlay o;
    o.name = r.id;
    o.polygon = r.polygon;
    switch (r.type) {
      case planner::RuleType::kOneWayRoad:
      case planner::RuleType::kTwoWayRoad:
        o.rgba = {0.15, 0.75, 0.25, 0.45};
        o.direction = r.direction;
        o.two_way = r.type == planner::RuleType::kTwoWayRoad;
        break;
      case planner::RuleType::kAvoid: o.rgba = {0.90, 0.15, 0.15, 0.45}; break;
      case planner::RuleType::kSpeedLimit: o.rgba = {0.95, 0.85, 0.10, 0.45}; break;
    }
    out.push_back(std::move(o));
  }
  return out;
}

}  // namespace aplnav::render
