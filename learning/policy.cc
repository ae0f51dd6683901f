// What every policy shares (see policy.h): the interface's checks, the LP memo and the "new path" test.
// The policies themselves are in policy_minvertex.cc, policy_vertexsearch.cc, policy_random.cc,
// policy_volume.cc and policy_infogain.cc (with policy_scored.cc, what the last two share).
#include "learning/policy.h"

#include <algorithm>

#include "worlds/errors.h"

namespace aplnav::learning {

std::vector<Candidate> Policy::propose(FeasibleSpace& space, LpCache& cache, const TaskView& task, const PathFn& path_of,
                                       std::uint64_t seed, PolicyStats* stats) const {
  if (needs_posterior() && !task.posterior) {
    throw InputError("policy " + name() + " needs the Bayesian learner's posterior over the weights; run it with "
                     "--learner bayes (minvertex, vertexsearch and random work with either learner)");
  }
  if (space.dim() == 0) return {};
  std::vector<Candidate> found = propose_in(space, cache, task, path_of, seed, stats);
  APLNAV_DEMAND_MSG(static_cast<int>(found.size()) <= std::max(k_, 0),
                    "policy " + name() + " proposed " + std::to_string(found.size()) + " weights, k = " +
                        std::to_string(k_));
  return found;
}

bool is_new_path(const PathInfo& p, const std::vector<const PathInfo*>& shown, const std::vector<Candidate>& found) {
  for (const PathInfo* s : shown) {
    if (same_path(*s, p) || same_features(*s, p)) return false;
  }
  for (const Candidate& c : found) {
    if (same_path(c.path, p) || same_features(c.path, p)) return false;
  }
  return true;
}

PathInfo counted_path(const PathFn& path_of, const planner::Weights& w, PolicyStats* stats) {
  if (stats) ++stats->path_searches;
  return path_of(w);
}

bool LpCache::Less::operator()(const Eigen::VectorXd& a, const Eigen::VectorXd& b) const {
  return std::lexicographical_compare(a.begin(), a.end(), b.begin(), b.end());
}

std::optional<Vertex> LpCache::minimize(FeasibleSpace& space, const Eigen::VectorXd& c, PolicyStats* stats) {
  if (stats) ++stats->lp_queries;
  const auto it = memo_.find(c);
  if (it != memo_.end()) return it->second;
  auto v = space.minimize(c);
  memo_.emplace(c, v);
  return v;
}

}  // namespace aplnav::learning
