// Per-iteration diagnostics of a learning session (issue 12): after each answer, how good the
// specification would be if the session stopped now, and how much is still open. The current
// specification w_t is the session's final rule applied to what it knows now (Session::final_weights).
//
//  - regret: the mean over tasks of cost(P(w_t)) / cost(P*) - 1 under the user's own cost, P* the
//    user's best path per task (the final record's "hidden-cost excess", now per iteration); only
//    where the user's cost is known (simulated users);
//  - time_ratio_task: the mean duration of the optimal paths for w_t over the tasks, divided by the same
//    for w = 0: the task time ratio itself (section 3.6), which is cheap with cached start trees;
//  - alpha_all: the share of the answers so far that chose the alternative;
//  - width: how much of the box is still possible (Session::remaining_size): for the feasible learner
//    the width of F along the normalised sum direction, (max - min of sum_k (w_k - l_k) / (u_k - l_k)) / d
//    over F, two LPs (1 for the box, 0 for a point); for the bayes learner the posterior samples' spread
//    relative to the prior's (1 before any answer); the two are not on one scale;
//  - distinct_paths: over a sample of weights (feasible: vertices of F minimising seeded random
//    objectives in normalised coordinates; bayes: evenly spaced posterior samples), the number of
//    distinct optimal paths of the tasks just evaluated, averaged over those tasks (1: the sample agrees
//    on every task; more: the answers still leave paths open).
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

#include <nlohmann/json.hpp>

#include "learning/feasible_space.h"
#include "learning/problem.h"
#include "learning/session.h"
#include "planner/weights.h"

namespace aplnav::learning {

struct Diagnostics {
  int iteration = 0;  // answers given so far (1 after the first)
  double regret = std::numeric_limits<double>::quiet_NaN();
  double time_ratio_task = 0.0;
  double alpha_all = 0.0;
  double width = 0.0;
  double distinct_paths = 0.0;
};

// The record's fields (regret null when unknown), numbers as the log prints them.
nlohmann::json diagnostics_json(const Diagnostics& d);

// The normalised width of F along the sum direction (see above).
double normalised_width(const FeasibleSpace& space);

// The mean number of distinct optimal paths of `tasks` over the given weights.
double distinct_optimal_paths(const std::vector<planner::Weights>& weights, const Problem& problem,
                              const std::vector<int>& tasks);
// The same over `samples` vertices of F minimising random objectives drawn from `seed`.
double distinct_optimal_paths(const FeasibleSpace& space, const Problem& problem, const std::vector<int>& tasks,
                              int samples, std::uint64_t seed);

// What one session's diagnostics need beyond the session: the durations under w = 0 (computed once)
// and the user's regret of a set of paths (one per task), if the user's cost is known.
class DiagnosticsProbe {
 public:
  using RegretFn = std::function<double(const std::vector<PathInfo>& paths)>;
  // `regret` may be empty (no user cost: regret stays NaN). `samples` weights for distinct_paths.
  DiagnosticsProbe(const Problem& problem, RegretFn regret, int samples = 8, int jobs = 1);

  // The diagnostics after the session's latest answer; `evaluated` are the tasks Algorithm 3 evaluated
  // for the query just answered; `seed` draws the sample of weights.
  Diagnostics measure(Session& session, const std::vector<int>& evaluated, std::uint64_t seed) const;

 private:
  const Problem& problem_;
  RegretFn regret_;
  int samples_;
  int jobs_;
  double base_mean_time_s_ = 0.0;
};

}  // namespace aplnav::learning
