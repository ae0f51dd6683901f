// The study interface's engines on the real planner (and, once wired, the learning session and the
// query renderer): what study_engine.h asks for. No HTTP here.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "app/study_engine.h"
#include "planner/lattice_graph.h"
#include "worlds/world.h"

namespace aplnav::study {

// The preview of the specification phase: for the rules being drawn, the initial-specification path
// (penalties at u, rewards at l: the path that follows every rule, paper section 4.2.3) of a few
// tasks, next to its base (time-only) duration. The lattice graph is built once.
class PlannerPreview : public PreviewEngine {
 public:
  // @throws InputError if the world has no tasks or its graph cannot be built.
  explicit PlannerPreview(const World& world, const planner::LatticeOptions& options = {});

  // Up to five tasks spread over the world's task list (every k-th task), in that order.
  std::vector<std::string> preview_tasks() const override;
  nlohmann::json preview(const std::string& rules_yaml, const std::vector<std::string>& tasks) override;

  const planner::LatticeGraph& graph() const { return graph_; }

 private:
  planner::LatticeGraph graph_;
  std::vector<int> preview_task_indices_;
};

}  // namespace aplnav::study
