// Policies that propose new weights for one task (paper section 3.4): vertexSearch (Algorithm 1),
// minVertex (Algorithm 2), a random vertex of F as a baseline, maximum regret (Wilde, Smith and Kulić
// 2020, carried over to this testbed's queries), and two policies that need the Bayesian learner's
// posterior (issue 12): volume removal (Sadigh et al. 2017) and information gain (Biyik et al. 2019),
// which score their candidates (see scored_candidates below). A proposed weight is new when the
// task's optimal path for it differs from every path already shown for the task ("w not in W" of
// Algorithms 1 and 2 read as in NOTES-paper.md: equivalence is decided on paths), and from the other
// weights proposed in the same call.
//
// A policy is a small interface registered by name (STYLE.md, extension points): each one lives in
// its own file (learning/policy_minvertex.cc, policy_vertexsearch.cc, policy_random.cc,
// policy_maxregret.cc, policy_volume.cc, policy_infogain.cc) and is listed in the table of
// learning/policy_registry.cc, which make_policy() reads. Adding a policy: one file that implements
// Policy and defines its factory, one line in that table, one line in learning/CMakeLists.txt; the
// battery of tests/learning/policy_test.cc then runs over it.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "learning/feasible_space.h"
#include "learning/posterior.h"
#include "learning/problem.h"
#include "planner/weights.h"

namespace aplnav::learning {

struct PolicyOptions {
  std::string name = "minvertex";  // a registered policy (policy_names()); session logs record it
  int k = 1;                       // weights to return (Algorithm 3 asks for 1)
  int i_max = 50;  // vertexSearch: vertices popped from the open list (<= 0: until it is empty);
                   // random: vertices drawn (<= 0: 50); volume, infogain: minVertex's (scored_candidates)
  int candidates = 16;  // volume, infogain: posterior samples whose optimal paths are tried per task;
                        // session logs record it when it is not 16
};

// A proposed weight with the task's optimal path for it. The weight is a vertex of F with its basis for
// the vertex policies, a posterior sample (no basis) for the posterior policies' samples.
struct Candidate {
  Candidate() = default;
  Candidate(Vertex v, PathInfo p, std::optional<double> s = std::nullopt)
      : vertex(std::move(v)), path(std::move(p)), score(s) {}

  Vertex vertex;
  PathInfo path;
  std::optional<double> score;  // the policy's objective for asking it (scoring policies only)
};

// Counters of the work a policy did for its tasks. They do not depend on how tasks are spread over
// threads (an LP answered from a worker's cache counts as asked), so they may be logged.
struct PolicyStats {
  int lp_queries = 0;  // LP optima asked for
  int path_searches = 0;
  int vertices_expanded = 0;
  // scoring policies only (session logs record these when scored or exact_ties is non-zero)
  int scored = 0;      // candidate pairs scored
  int near_ties = 0;   // of those, near-ties (QueryPrediction::near_tie)
  int exact_ties = 0;  // new paths dropped for having the best path's features and time
};

// Memo of LP optima over one unchanged F, shared by the tasks of one query selection: minVertex asks
// every task for argmin 1.w and for the same few search directions. Not thread-safe (one per worker).
class LpCache {
 public:
  std::optional<Vertex> minimize(FeasibleSpace& space, const Eigen::VectorXd& c, PolicyStats* stats);

 private:
  // objectives ordered lexicographically by their coefficients
  struct Less {
    bool operator()(const Eigen::VectorXd& a, const Eigen::VectorXd& b) const;
  };
  std::map<Eigen::VectorXd, std::optional<Vertex>, Less> memo_;
};

// The optimal path of the task at hand for a weight.
using PathFn = std::function<PathInfo(const planner::Weights& w)>;

// What a policy knows of one task (and, through `posterior`, of the user's weights).
struct TaskView {
  TaskView() = default;
  TaskView(std::vector<const PathInfo*> shown_paths, const Vertex* best_weight, const PathInfo* current_best = nullptr,
           const Posterior* belief = nullptr)
      : shown(std::move(shown_paths)), best(best_weight), best_path(current_best), posterior(belief) {}

  std::vector<const PathInfo*> shown;  // W_i as paths: every path shown for the task, the best included
  const Vertex* best = nullptr;        // w_best, the weight of the current best path (may have left F)
  const PathInfo* best_path = nullptr;  // P_best, the current best path (needed by the posterior policies)
  const Posterior* posterior = nullptr;  // the bayes learner's posterior over w; nullptr with `feasible`
};

// A query policy: proposes up to k new weights for one task. A policy is a description (its name and
// options), immutable once made; the state of a call is in its arguments, so one policy serves every
// worker thread of Algorithm 3 at once.
class Policy {
 public:
  explicit Policy(const PolicyOptions& options) : k_(options.k), i_max_(options.i_max) {}
  virtual ~Policy() = default;
  Policy(const Policy&) = delete;
  Policy& operator=(const Policy&) = delete;

  // The name it is registered under, as session logs record it.
  virtual std::string name() const = 0;
  // True if it proposes from the posterior (TaskView::posterior) and cannot run without one.
  virtual bool needs_posterior() const { return false; }
  // True if its candidates carry a score (Candidate::score), by which Algorithm 3 then chooses between
  // tasks unless told otherwise (MaxScore, learning/query_selection.h).
  virtual bool scores() const { return false; }
  int k() const { return k_; }
  int i_max() const { return i_max_; }

  // At most k candidates for the task, each a weight (a vertex of `space`, or a posterior sample inside
  // the bounds) whose optimal path (`path_of`) is new: none of task.shown and none of the other
  // candidates. Empty when the space has no dimension or the policy finds nothing new. `cache` memoises
  // LP optima over the unchanged `space`; `seed` feeds policies that draw; `stats`, if given, counts the
  // work.
  // @throws InputError if the policy needs a posterior and task.posterior is nullptr.
  std::vector<Candidate> propose(FeasibleSpace& space, LpCache& cache, const TaskView& task, const PathFn& path_of,
                                 std::uint64_t seed, PolicyStats* stats = nullptr) const;

 private:
  // propose() for a space of at least one dimension.
  virtual std::vector<Candidate> propose_in(FeasibleSpace& space, LpCache& cache, const TaskView& task,
                                            const PathFn& path_of, std::uint64_t seed, PolicyStats* stats) const = 0;

  int k_;
  int i_max_;
};

// The policy registered as options.name, with options.k and options.i_max.
// @throws InputError listing the registered names if options.name is none of them.
std::unique_ptr<Policy> make_policy(const PolicyOptions& options);
// The registered policy names, in the registry's order ("minvertex", "vertexsearch", "random", "maxregret",
// "volume", "infogain").
std::vector<std::string> policy_names();
// Policy::needs_posterior() and Policy::scores() of the policy registered as `name`.
// @throws InputError listing the registered names if there is none.
bool policy_needs_posterior(const std::string& name);
bool policy_scores(const std::string& name);
// `name` itself, if a policy is registered under it: for checking a flag or a log's header early.
// @throws InputError listing the registered names otherwise.
std::string checked_policy_name(const std::string& name);

// True if p equals none of the shown paths and none of the candidates found so far ("w not in W"),
// neither as a path nor in features and time (same_features): a path with a shown path's phi and t
// costs the same under every w, so asking about the two would tell nothing (eq. 2 gives 0 <= 0).
bool is_new_path(const PathInfo& p, const std::vector<const PathInfo*>& shown, const std::vector<Candidate>& found);
// The task's optimal path for w, counted as a path search in `stats` if given.
PathInfo counted_path(const PathFn& path_of, const planner::Weights& w, PolicyStats* stats);

// Algorithm 1: depth-first search over adjacent vertices of F from `start`, collecting up to k new
// weights within i_max pops. Line 11's "w~ is not labelled as discovered" is read as "w' is not".
// (learning/policy_vertexsearch.cc)
std::vector<Candidate> vertex_search(FeasibleSpace& space, const Vertex& start, int k, int i_max,
                                     const std::vector<const PathInfo*>& shown, const PathFn& path_of,
                                     PolicyStats* stats = nullptr);

// Algorithm 2: w^ = argmin 1.w over F (bounds included); then for every constraint i with
// phi_i(P(w^)) > 0, in index order, the direction c = 1 with c_i = -1 (maximise w_i, minimise the
// rest); then vertexSearch from w^ for what is still missing. (learning/policy_minvertex.cc)
std::vector<Candidate> min_vertex(FeasibleSpace& space, LpCache& cache, int k, int i_max,
                                  const std::vector<const PathInfo*>& shown, const PathFn& path_of,
                                  PolicyStats* stats = nullptr);

// The baseline: vertices of F minimising random objectives (each c_k standard normal divided by the
// width of [l_k, u_k], so that every weight counts alike), up to i_max draws, until k are new.
// (learning/policy_random.cc)
std::vector<Candidate> random_vertices(FeasibleSpace& space, int k, int i_max, std::uint64_t seed,
                                       const std::vector<const PathInfo*>& shown, const PathFn& path_of,
                                       PolicyStats* stats = nullptr);

// The candidates of the posterior policies (volume, infogain), in this order: minVertex's proposal from
// F (min_vertex with k = 1 and i_max, so that a new vertex path is found whenever minvertex finds one),
// then the task's optimal paths for `samples` of the posterior's samples, evenly spaced (samples i * M / n,
// i = 0..n-1; n = min(samples, M)). Each new path is paired with the current best path and scored by
// `score` of what the posterior predicts of that query (Posterior::predict); a path with the best path's
// features and time (an exact tie, which no answer can tell apart) is dropped and counted. Returns the
// k highest scores, the earlier candidate first among equals. (learning/policy_scored.cc)
// @pre task.posterior and task.best_path are set.
std::vector<Candidate> scored_candidates(FeasibleSpace& space, LpCache& cache, const TaskView& task,
                                         const PathFn& path_of, int k, int i_max, int samples,
                                         const std::function<double(const QueryPrediction&)>& score,
                                         PolicyStats* stats = nullptr);
// The regret of keeping path `kept` for a user whose weights are w, as a ratio (Wilde et al. 2020's
// error ratio, less one): C_w(kept) / C_w(optimal) - 1, where `optimal` is the task's optimal path for
// w, so the result is >= 0 (0: keeping `kept` costs that user nothing; 0.25: a quarter more than the
// best). Rounding below 0 reads 0; if C_w(optimal) <= 0 (only with negative edge costs), +infinity when
// `kept` costs more, else 0.
double regret_ratio(const PathInfo& kept, const PathInfo& optimal, const planner::Weights& w);

// Maximum regret for one task (Wilde, Smith and Kulić 2020, carried over; learning/policy_maxregret.cc
// and README "Policies" give every choice): the alternatives P_w whose weight w in F makes keeping the
// task's current best path P_best most regrettable, regret_ratio(P_best, P_w, w) largest, each with that
// regret as Candidate::score. P_best is the task's optimal path for task.best (the first shown path
// without one). Candidate weights are vertices of F: the vertex most adverse to P_best, argmin and
// argmax of 1.w, `draws` random objectives in normalised coordinates from `seed`, then refinement
// rounds that move to the weight where the most regretful path found beats P_best by the largest ratio
// (Dinkelbach's method, LPs only). New paths only ("w not in W"), the most regretful first, at most k.
// If fewer than k are new, vertexSearch from the vertex nearest task.best (at most `pops` pops, <= 0:
// until the open list is empty) looks for more, which are refined like the rest. Deterministic for a
// seed.
std::vector<Candidate> max_regret(FeasibleSpace& space, LpCache& cache, int k, int draws, int pops, std::uint64_t seed,
                                  const TaskView& task, const PathFn& path_of, PolicyStats* stats = nullptr);

}  // namespace aplnav::learning
