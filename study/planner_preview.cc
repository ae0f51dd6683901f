// The specification phase's preview on the planner (study/planner_preview.h).
#include "study/planner_preview.h"

#include <algorithm>

#include "planner/constraints.h"
#include "worlds/rules.h"
#include "planner/search.h"
#include "worlds/errors.h"

namespace aplnav::study {
namespace {

using nlohmann::json;

// Each rule once, in the order its constraints come.
std::vector<std::string> ids_of(const planner::ConstraintSet& constraints, const std::vector<int>& indices) {
  std::vector<std::string> out;
  for (const int k : indices) {
    const std::string& id = constraints[k].rule_id;
    if (std::find(out.begin(), out.end(), id) == out.end()) out.push_back(id);
  }
  return out;
}

}  // namespace

PlannerPreview::PlannerPreview(StudyScenarios scenarios) : scenarios_(std::move(scenarios)) {
  for (int k = 0; k < scenarios_.size(); ++k) {
    const planner::Scenario& base = scenarios_.at(k);
    const int n = static_cast<int>(base.graph().tasks().size());
    if (n == 0) throw InputError(base.world().name + ": the world has no tasks, so there is nothing to preview or learn");
    const int count = std::min(n, 5);
    std::vector<int>& indices = preview_task_indices_.emplace_back();
    for (int i = 0; i < count; ++i) indices.push_back(i * n / count);
  }
}

std::vector<std::string> PlannerPreview::preview_tasks(const std::string& condition) const {
  const int k = scenarios_.index_of(condition);
  std::vector<std::string> out;
  for (const int i : preview_task_indices_[static_cast<std::size_t>(k)]) {
    out.push_back(scenarios_.at(k).graph().tasks()[static_cast<std::size_t>(i)].name);
  }
  return out;
}

json PlannerPreview::preview(const std::string& condition, const std::string& rules_yaml,
                             const std::vector<std::string>& tasks) {
  const planner::Scenario scenario = scenarios_.of(condition).with_rules(rules_yaml, "rules");
  const planner::LatticeGraph& graph = scenario.graph();
  const planner::ConstraintSet& constraints = scenario.constraints();
  const planner::Weights w_init = constraints.initial_weights();
  const planner::Weights w_base = constraints.base_weights();
  planner::SearchWorkspace ws;
  json out = {{"tasks", json::array()}};
  for (const std::string& name : tasks) {
    // only the offered tasks
    const auto offered = preview_tasks(condition);
    if (std::find(offered.begin(), offered.end(), name) == offered.end()) {
      throw InputError("preview: task '" + name + "' is not one of the preview tasks");
    }
    const auto it = std::find_if(graph.tasks().begin(), graph.tasks().end(),
                                 [&](const planner::GraphTask& t) { return t.name == name; });
    const planner::Path path = scenario.plan(w_init, it->source, it->target, ws);
    const planner::Path base = scenario.plan(w_base, it->source, it->target, ws);
    json points = json::array();
    for (const int v : path.vertices) points.push_back({graph.position(v).x(), graph.position(v).y()});
    out["tasks"].push_back({{"task", name},
                            {"time_s", path.time_s},
                            {"base_time_s", base.time_s},
                            {"points", points},
                            {"violated", ids_of(constraints, path.violated)},
                            {"roads", ids_of(constraints, path.roads)}});
  }
  return out;
}

}  // namespace aplnav::study
