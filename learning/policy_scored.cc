// What the posterior policies (volume, infogain) share: their candidate alternatives and the scoring of
// each (best path, alternative) pair under the posterior (see scored_candidates in policy.h).
//
// Choices the papers leave open, because they optimise over a continuous trajectory space and this
// testbed asks about paths on a graph:
//  - Candidates. Sadigh et al. (2017) optimise the query's two trajectories directly; Biyik et al.
//    (2019) search a fixed pool of trajectories. Here one side of every query is the task's current best
//    path (the paper's interaction, section 3.4), and the other is drawn from a pool of paths that are
//    optimal for some plausible weight: the optimal paths of PolicyOptions::candidates (default 16)
//    posterior samples, evenly spaced through the sample set, plus minVertex's proposal from F (the
//    candidate the study's policy would ask), so the pool never misses a new vertex path minvertex would
//    find. Paths already shown for the task are not candidates (as for every policy).
//  - Exact ties (the same features and time as the best path) are never candidates: every weight gives
//    them the same cost, so P(answer) = 1/2 whatever w is; volume removal would rate them highest.
//    Near-ties (every sample within kNearTie of a coin flip) are kept, scored and counted.
//  - The score is computed over all M posterior samples, the likelihood's beta being the learner's
//    (PosteriorOptions::beta), and the policy returns the k best-scoring candidates; Algorithm 3 then
//    chooses between tasks by the same score (MaxScore).
#include <algorithm>
#include <numeric>

#include "learning/policy.h"
#include "worlds/errors.h"

namespace aplnav::learning {

std::vector<Candidate> scored_candidates(FeasibleSpace& space, LpCache& cache, const TaskView& task,
                                         const PathFn& path_of, int k, int i_max, int samples,
                                         const std::function<double(const QueryPrediction&)>& score,
                                         PolicyStats* stats) {
  APLNAV_DEMAND_MSG(task.posterior && task.best_path, "scored candidates need the posterior and the best path");
  std::vector<Candidate> pool;
  if (space.dim() == 0 || k <= 0) return pool;
  const Posterior& posterior = *task.posterior;
  const PathInfo& best = *task.best_path;

  // a new path joins the pool, scored, unless it ties the best path exactly
  auto consider = [&](Vertex weight, PathInfo path) {
    if (same_features(path, best) && !same_path(path, best)) {
      if (stats) ++stats->exact_ties;
      return;
    }
    if (!is_new_path(path, task.shown, pool)) return;
    const QueryPrediction q = posterior.predict(best, path);
    if (stats) {
      ++stats->scored;
      stats->near_ties += q.near_tie;
    }
    pool.push_back(Candidate{std::move(weight), std::move(path), score(q)});
  };

  // minVertex's proposal from F
  for (Candidate& c : min_vertex(space, cache, 1, i_max, task.shown, path_of, stats)) {
    consider(std::move(c.vertex), std::move(c.path));
  }

  // the optimal paths of evenly spaced posterior samples
  const int m = posterior.size();
  const int n = std::min(std::max(samples, 0), m);
  for (int j = 0; j < n; ++j) {
    const int i = static_cast<int>(static_cast<long long>(j) * m / n);
    Vertex weight;
    weight.w = posterior.sample(i);
    PathInfo path = counted_path(path_of, weight.w, stats);
    consider(std::move(weight), std::move(path));
  }

  // the k best, the earlier first among equals
  std::vector<std::size_t> order(pool.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return *pool[a].score > *pool[b].score; });
  std::vector<Candidate> out;
  for (std::size_t j = 0; j < order.size() && static_cast<int>(out.size()) < k; ++j) out.push_back(std::move(pool[order[j]]));
  return out;
}

}  // namespace aplnav::learning
