// The specification phase's preview on the real planner: what study/engine.h's PreviewEngine asks for.
// No HTTP here.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "study/engine.h"
#include "study/scenarios.h"
#include "planner/scenario.h"
#include "worlds/world.h"

namespace aplnav::study {

// The preview of the specification phase: for the rules being drawn, the initial-specification path
// (penalties at u, rewards at l: the path that follows every rule, paper section 4.2.3) of a few
// tasks, next to its base (time-only) duration, on the scenario of the participant's condition (its
// world and graph, built once; each call gives it the rules being drawn).
class PlannerPreview : public PreviewEngine {
 public:
  // @throws InputError if a scenario's world has no tasks.
  explicit PlannerPreview(StudyScenarios scenarios);

  // Up to five tasks spread over the condition's world's task list (every k-th task), in that order.
  std::vector<std::string> preview_tasks(const std::string& condition) const override;
  nlohmann::json preview(const std::string& condition, const std::string& rules_yaml,
                         const std::vector<std::string>& tasks) override;

  const StudyScenarios& scenarios() const { return scenarios_; }

 private:
  StudyScenarios scenarios_;
  std::vector<std::vector<int>> preview_task_indices_;  // per scenario
};

}  // namespace aplnav::study
