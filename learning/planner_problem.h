// The learner's Problem (learning/problem.h) on the planner: the world's tasks on the lattice
// multigraph, the specification's constraints with their bounds, optimal paths by the planner's
// deterministic Dijkstra, and the planner's metrics.
//
// Speed. Algorithm 3 asks for the optimal paths of many tasks under the same few weight vectors
// (minVertex's argmin 1.w is the same for every task). Each thread therefore keeps, for the last few
// weight vectors it saw, the edge costs and one single-source shortest-path tree per start vertex; a
// task's path is read off the tree of its start. The tree gives exactly the path the targeted search
// gives (the search settles vertices in the same order either way), so caching changes no result.
#pragma once

#include <atomic>
#include <cstdint>
#include <vector>

#include "learning/problem.h"
#include "planner/constraints.h"
#include "planner/lattice_graph.h"
#include "planner/metrics.h"
#include "planner/scenario.h"
#include "planner/search.h"

namespace aplnav::learning {

class PlannerProblem : public Problem {
 public:
  // The problem of a scenario; `baseline` must be that of the scenario's graph (planner::compute_baseline
  // with the same `metrics` options). `metrics` sets the threads and whether the global time ratio (one
  // search per vertex) is computed.
  PlannerProblem(planner::Scenario scenario, const planner::MetricsBaseline& baseline,
                 planner::MetricsOptions metrics = {});

  int num_tasks() const override { return static_cast<int>(graph_.tasks().size()); }
  std::string task_name(int task) const override { return graph_.tasks()[static_cast<std::size_t>(task)].name; }
  const std::vector<ConstraintInfo>& constraints() const override { return info_; }
  PathInfo optimal_path(int task, const planner::Weights& w) const override;
  SpecMetrics metrics(const planner::Weights& w) const override;

  // The planner's description of the optimal path (violated rules, roads, cost) for a task.
  planner::Path planner_path(int task, const planner::Weights& w) const;

  // Forgets every thread's cached costs and trees, for benchmarks that must not reuse them; each thread
  // forgets its own at its next lookup and keeps the memory, as replacing an entry does. Query
  // selection's helper threads live as long as the process and keep their caches between selections
  // (learning/query_selection.cc), so forgetting only the calling thread's would leave theirs warm.
  static void forget_thread_cache();

  const planner::Scenario& scenario() const { return scenario_; }
  const planner::LatticeGraph& graph() const { return graph_; }
  const planner::ConstraintSet& constraint_set() const { return constraints_; }

 private:
  planner::Scenario scenario_;
  const planner::LatticeGraph& graph_;         // the scenario's (shared, immutable)
  const planner::ConstraintSet& constraints_;  // the scenario's
  planner::MetricsBaseline baseline_;
  planner::MetricsOptions metrics_options_;
  std::vector<ConstraintInfo> info_;
  std::uint64_t serial_;  // tells this problem's cached trees from another's
};

// PathInfo from a planner path.
PathInfo to_path_info(const planner::Path& path);

}  // namespace aplnav::learning
