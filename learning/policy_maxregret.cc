// The maxregret policy: maximum regret (Wilde, Smith and Kulić 2020, "Active preference learning using
// maximum regret", IROS), carried over to this testbed's queries (see policy.h and README "Policies").
//
// The paper asks the pair of solutions (P_w, P_w') of two feasible weights whose regret is largest: how
// much a user with weights w loses, as a ratio of costs, if given w''s solution. Here a query always shows
// the task's current best path P_best and one alternative, so one side of the pair is fixed: the policy
// looks for the weight w of F under which keeping P_best is most regrettable and offers P_w. This is the
// regret of the current recommendation (what the robot would do now for this task), which a rejected
// alternative rules out (the half-space C(P_best) <= C(P_w) drops w) and an accepted one replaces. Pairs
// of two other paths, which the paper also considers, are never asked: the interface cannot show them.
//
// Choices the paper leaves open, or that the carry-over makes:
// - Regret as a ratio, C_w(P_best) / C_w(P_w) - 1 (regret_ratio): the paper's "error ratio", and the
//   same relative excess as the session's hidden-cost measure. An absolute gap in seconds would make long
//   tasks look more regrettable than short ones when Algorithm 3 compares tasks (TaskChoice maxscore).
// - Candidate weights are vertices of F, not samples from its interior: for a fixed alternative P the
//   ratio C_w(P_best) / C_w(P) is linear-fractional in w, so its maximum over the polytope F lies at a
//   vertex, and so does the maximum over all P. Vertices come from LPs, which cost little next to the
//   path search each vertex needs (perf on the facility, one LP per searched vertex: 72% of the time in
//   the planner's search and edge costs, 11% in GLPK):
//   1. the vertex most adverse to P_best: every weight of a constraint P_best uses at its largest, every
//      other at its smallest (objective +-1 / (u_k - l_k), normalised coordinates as NOTES-research asks);
//   2. argmin and argmax of 1.w, as minVertex and the final specification use them (shared by the tasks
//      of a worker through the LP cache, and their edge costs through the planner's cache);
//   3. kDraws = 8 random objectives c_k = N(0, 1) / (u_k - l_k), as the random policy draws them, from
//      the call's seed;
//   4. refinement, up to kRefineRounds = 8 rounds: each takes the most regretful path P not yet refined
//      (once per path: the pair's maximum does not depend on where it starts) and moves to the weight of
//      F where P beats P_best by the largest ratio, max_w C_w(P_best) / C_w(P), by Dinkelbach's method
//      (each step an LP maximising C_w(P_best) - lambda C_w(P), at most kDinkelbachSteps = 4). The
//      optimal path there is at least as good as P, so its regret is at least that ratio: the regret of
//      a pair of paths, maximised over F by LP rather than over sampled weights.
//   The current best weight is not a candidate: its path is P_best, of regret 0. On the facility (76
//   constraints, 36 of the 72 tasks, before and after 10 answers) steps 1-4 find 95% and 93% of the mean
//   largest regret that 100 draws and 40 rounds find (3.53 against 3.73, 2.94 against 3.16), with about
//   15 path searches per task instead of 113; 200 draws with 8 rounds find 3.51 and 3.11.
// - Alternatives are new paths only ("w not in W"): paths already shown for the task are never offered
//   again, even when their regret is large (an answer about them is in F already, unless set aside as
//   inconsistent); they may still be refined from. A path found at several weights keeps the weight of
//   its largest regret. Ties in regret keep the order found (steps 1-4 in turn).
// - Completeness: if fewer than k new paths turn up, vertexSearch (Algorithm 1) from the vertex nearest
//   the best weight looks for the rest, at most i_max pops (<= 0: until the open list is empty), as
//   minVertex's last step does, so with i_max <= 0 the policy finds a new path whenever a vertex of F
//   has one. What it finds joins the candidates and is refined like them (another kRefineRounds): the
//   first new path a depth-first search meets is seldom at its most regrettable weight.
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <random>

#include "learning/policy.h"
#include "learning/random.h"

namespace aplnav::learning {
namespace {

constexpr int kDraws = 8;            // random objectives per call
constexpr int kRefineRounds = 8;     // refinement rounds at most, before and after vertexSearch
constexpr int kDinkelbachSteps = 4;  // LPs per refinement round at most

// Maximum regret for one task; i_max bounds the pops of the vertexSearch that completes it.
class MaxRegretPolicy : public Policy {
 public:
  using Policy::Policy;
  std::string name() const override { return "maxregret"; }
  // its candidates carry their regret, so Algorithm 3 chooses between tasks by it (maxscore)
  bool scores() const override { return true; }

 private:
  std::vector<Candidate> propose_in(FeasibleSpace& space, LpCache& cache, const TaskView& task, const PathFn& path_of,
                                    std::uint64_t seed, PolicyStats* stats) const override {
    return max_regret(space, cache, k(), kDraws, i_max(), seed, task, path_of, stats);
  }
};

// The ratio C_w(num) / C_w(den); +infinity for a non-positive denominator under a dearer numerator.
double cost_ratio(const PathInfo& num, const PathInfo& den, const planner::Weights& w) {
  const double n = path_cost(num, w), d = path_cost(den, w);
  if (d > 0.0) return n / d;
  return n > d ? std::numeric_limits<double>::infinity() : 1.0;
}

// Dinkelbach's method for max_w C_w(kept) / C_w(p) over F, from the weight `from`: each step maximises
// C_w(kept) - lambda C_w(p) (an LP over w) and moves lambda to the ratio at its optimum, until that
// optimum is not above 0 (lambda is then the maximum) or the steps run out. The last weight that raised
// the ratio, or nullopt if none did.
std::optional<Vertex> worst_weight_for_pair(FeasibleSpace& space, const PathInfo& kept, const PathInfo& p,
                                            const Vertex& from, PolicyStats* stats) {
  const Eigen::VectorXd phi_kept = phi_vector(kept), phi_p = phi_vector(p);
  double lambda = cost_ratio(kept, p, from.w);
  if (!std::isfinite(lambda)) return std::nullopt;
  std::optional<Vertex> best;
  for (int step = 0; step < kDinkelbachSteps; ++step) {
    // maximise (phi_kept - lambda phi_p) . w, the constant t_kept - lambda t_p aside
    const Eigen::VectorXd c = lambda * phi_p - phi_kept;
    if (stats) ++stats->lp_queries;
    std::optional<Vertex> v = space.minimize(c);
    if (!v) break;
    const double n = path_cost(kept, v->w), d = path_cost(p, v->w);
    const double gap = n - lambda * d;
    if (!(d > 0.0) || gap <= 1e-9 * (std::abs(n) + std::abs(lambda * d))) break;
    lambda = n / d;
    best = std::move(v);
  }
  return best;
}

// The vertices one call has tried as a user's weight: each with the task's optimal path for it and the
// regret of keeping P_best there.
class RegretPool {
 public:
  RegretPool(FeasibleSpace& space, const PathFn& path_of, const std::optional<PathInfo>& reference, PolicyStats* stats)
      : space_(space), path_of_(path_of), reference_(reference), stats_(stats) {}

  // Searches the path of v and adds it, unless v is nullopt or a point already tried.
  void add(std::optional<Vertex> v) {
    if (!v) return;
    for (const Tried& t : tried_) {
      if (space_.same_point(t.c.vertex.w, v->w)) return;
    }
    PathInfo p = counted_path(path_of_, v->w, stats_);
    add(Candidate{std::move(*v), std::move(p), 0.0});
  }

  // Adds a vertex whose path is known (no point check, no search).
  void add(Candidate c) {
    c.score = regret_of(c.path, c.vertex.w);
    if (reference_ && stats_) ++stats_->scored;  // a pair (P_best, this path) scored
    tried_.push_back(Tried{std::move(c), false});
  }

  double regret_of(const PathInfo& p, const planner::Weights& w) const {
    return reference_ ? regret_ratio(*reference_, p, w) : 0.0;
  }

  // Up to `rounds` refinements: the most regretful path not yet refined, other than P_best, is refined
  // once; the weight where it beats P_best by the largest ratio joins the pool.
  void refine(int rounds) {
    for (int round = 0; reference_ && round < rounds; ++round) {
      Tried* top = nullptr;
      for (Tried& t : tried_) {
        if (t.refined || !(t.c.score > 0.0) || same_path(t.c.path, *reference_)) continue;
        if (!top || t.c.score > top->c.score) top = &t;
      }
      if (!top) return;
      // the pair's maximum does not depend on where Dinkelbach starts: once per path
      for (Tried& t : tried_) t.refined = t.refined || same_path(t.c.path, top->c.path);
      const Candidate from = top->c;  // add() may move the pool
      add(worst_weight_for_pair(space_, *reference_, from.path, from.vertex, stats_));
    }
  }

  // The new paths of the pool, most regretful first (ties in the order tried), at most k; a path found at
  // several weights comes with the weight of its largest regret.
  std::vector<Candidate> best_new(int k, const std::vector<const PathInfo*>& shown) const {
    std::vector<std::size_t> order(tried_.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return tried_[a].c.score > tried_[b].c.score; });
    std::vector<Candidate> out;
    for (const std::size_t i : order) {
      if (static_cast<int>(out.size()) >= k) break;
      const Candidate& c = tried_[i].c;
      if (!is_new_path(c.path, shown, out) || (reference_ && (same_path(c.path, *reference_) || same_features(c.path, *reference_)))) continue;
      out.push_back(c);
    }
    return out;
  }

 private:
  struct Tried {
    Candidate c;
    bool refined = false;
  };
  FeasibleSpace& space_;
  const PathFn& path_of_;
  const std::optional<PathInfo>& reference_;
  PolicyStats* stats_;
  std::vector<Tried> tried_;
};

}  // namespace

// The factory policy_registry.cc lists.
std::unique_ptr<Policy> make_maxregret_policy(const PolicyOptions& options) {
  return std::make_unique<MaxRegretPolicy>(options);
}

double regret_ratio(const PathInfo& kept, const PathInfo& optimal, const planner::Weights& w) {
  const double r = cost_ratio(kept, optimal, w) - 1.0;
  return r > 0.0 ? r : 0.0;
}

std::vector<Candidate> max_regret(FeasibleSpace& space, LpCache& cache, int k, int draws, int pops, std::uint64_t seed,
                                  const TaskView& task, const PathFn& path_of, PolicyStats* stats) {
  const int d = space.dim();
  if (d == 0 || k <= 0) return {};

  // P_best: the best weight's optimal path, else the first path shown
  std::optional<PathInfo> reference;
  if (task.best) {
    reference = counted_path(path_of, task.best->w, stats);
  } else if (!task.shown.empty()) {
    reference = *task.shown.front();
  }
  RegretPool pool(space, path_of, reference, stats);

  // the weight most adverse to P_best: the weights of the constraints it uses at their largest (rewards
  // at 0, penalties at u), every other at its smallest, in normalised coordinates
  if (reference) {
    Eigen::VectorXd c(d);
    for (int j = 0; j < d; ++j) {
      const double width = space.upper()[j] - space.lower()[j];
      const double sign = reference->phi[static_cast<std::size_t>(j)] > 0 ? -1.0 : 1.0;
      c[j] = width > 0.0 ? sign / width : 0.0;
    }
    if (stats) ++stats->lp_queries;
    pool.add(space.minimize(c));
  }

  // the extreme weights of 1.w, shared by every task through the cache
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(d);
  pool.add(cache.minimize(space, ones, stats));
  pool.add(cache.minimize(space, -ones, stats));

  // random objectives, each weight scaled by its range
  std::mt19937_64 rng(seed);
  for (int i = 0; i < draws; ++i) {
    Eigen::VectorXd c(d);
    for (int j = 0; j < d; ++j) {
      const double width = space.upper()[j] - space.lower()[j];
      c[j] = width > 0.0 ? standard_normal(rng) / width : 0.0;
    }
    if (stats) ++stats->lp_queries;
    pool.add(space.minimize(c));
  }

  // refinement: where the most regretful paths beat P_best the most
  pool.refine(kRefineRounds);
  std::vector<Candidate> found = pool.best_new(k, task.shown);
  if (static_cast<int>(found.size()) >= k) return found;

  // too few: vertexSearch from the vertex nearest the best weight, with P_best and what was found
  // counting as shown; what it finds is refined like the rest
  std::optional<Vertex> start;
  if (task.best) start = space.vertex_near(*task.best);
  if (!start) start = cache.minimize(space, ones, stats);
  if (!start) return found;
  std::vector<const PathInfo*> known = task.shown;
  if (reference) known.push_back(&*reference);
  for (const Candidate& c : found) known.push_back(&c.path);
  const int missing = k - static_cast<int>(found.size());
  std::vector<Candidate> more = vertex_search(space, *start, missing, pops, known, path_of, stats);
  if (more.empty()) return found;
  for (Candidate& c : more) pool.add(std::move(c));
  pool.refine(kRefineRounds);
  return pool.best_new(k, task.shown);
}

}  // namespace aplnav::learning
