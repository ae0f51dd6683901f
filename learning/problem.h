// What the learner knows of a planning problem: tasks, constraints with their bounds, the optimal path
// of a task for any weight vector, and the metrics of a specification. The learner works on this
// interface only; learning/planner_problem.h implements it on the planner's lattice graph, and the
// tests implement it on small graphs whose paths they enumerate.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "planner/weights.h"

namespace aplnav::learning {

// A path as the learner sees it.
struct PathInfo {
  std::vector<int> edges;     // edge ids in order: the path's identity
  std::vector<int> vertices;  // vertex ids in order (for drawing; may be empty)
  double time_s = 0.0;        // t(P) [s]
  std::vector<int> phi;       // phi(P): edges of P in each constraint E_k (section 3.3.2)
  std::uint64_t hash = 0;     // of `edges`, see hash_edges()
};

// FNV-1a over the edge ids.
std::uint64_t hash_edges(const std::vector<int>& edges);
// Equivalence (section 3.3.3) is decided on paths: two weights are equivalent for a task when its
// optimal paths for them are this same path.
bool same_path(const PathInfo& a, const PathInfo& b);
// C(P) = phi(P) . w + t(P) (section 3.3.2).
double path_cost(const PathInfo& p, const planner::Weights& w);
// phi as a vector of doubles.
Eigen::VectorXd phi_vector(const PathInfo& p);

// One constraint gamma_k of the specification.
struct ConstraintInfo {
  std::string id;       // e.g. "aisle_east.reward"
  std::string rule_id;  // the rule it comes from
  bool penalty = true;  // penalty (w >= 0) or reward (w <= 0)
  double lower = 0.0;   // l_k
  double upper = 0.0;   // u_k
  // The kind of the rule as rules.yaml spells it ("one_way_road", "two_way_road", "avoid",
  // "speed_limit"; worlds/rules.h), "" when the problem does not say (simulated users draw their
  // hidden importances by it).
  std::string rule_kind;
};

// The metrics of a specification (section 3.6).
struct SpecMetrics {
  double time_ratio_task = 0.0;
  double time_ratio_global = 0.0;  // NaN when not computed
  double entropy_ratio = 0.0;
};

class Problem {
 public:
  virtual ~Problem() = default;

  virtual int num_tasks() const = 0;
  virtual std::string task_name(int task) const = 0;
  virtual const std::vector<ConstraintInfo>& constraints() const = 0;

  // The optimal path of a task for weights w, with ties broken the same way every time.
  // Must be safe to call from several threads at once.
  virtual PathInfo optimal_path(int task, const planner::Weights& w) const = 0;
  // The optimal paths of several tasks for the same w (implementations may share work, e.g. one
  // single-source search per start). Default: one optimal_path() call per task.
  virtual std::vector<PathInfo> optimal_paths(const std::vector<int>& tasks, const planner::Weights& w) const;

  // The metrics of the specification with weights w. Must be thread-safe.
  virtual SpecMetrics metrics(const planner::Weights& w) const = 0;

  int dim() const { return static_cast<int>(constraints().size()); }
  planner::Weights lower() const;
  planner::Weights upper() const;
  // w^0 of section 3.4: penalties at u, rewards at l.
  planner::Weights initial_weights() const;
  // The ids of the rules a path violates: rules of penalty constraints with phi > 0, each once, in
  // constraint order.
  std::vector<std::string> violated_rules(const PathInfo& p) const;
  // The ids of the penalty constraints a path touches (phi > 0).
  std::vector<std::string> violated_constraints(const PathInfo& p) const;
};

}  // namespace aplnav::learning
