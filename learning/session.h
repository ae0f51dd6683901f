// A learning session (paper sections 3.4, 3.5, 4.2.3): the mutable state of learning one user's
// specification over all tasks of a problem. Each iteration selects a query by Algorithm 3, the user
// answers, the answer's half-space (eq. 2) joins the shared feasible space F, and the task's best path
// is updated. Learning is passive across tasks: the other tasks see the smaller F, but their best
// paths stay the ones approved (or initial) until they are asked.
//
// Inconsistent feedback. An answer whose half-space would leave F empty (possible with noisy or human
// users, and when a task's best weight has left F through passive learning), or would leave no weight
// that holds it and the answers kept so far strictly (FeasibleSpace::admits_strictly: two answers
// that pin F to a hyperplane, e.g. A over B and C over D with opposite half-spaces), is kept as an answer
// (counted, and the chosen path still becomes or stays the best one), but its half-space is set aside:
// F stays as it was, so learning goes on. The shown path is still recorded, so it is not asked again.
//
// Learner models (learning/learner.h). With `bayes` the session also keeps a posterior over w
// (learning/posterior.h), seeded with derive_seed(seed, kPosteriorStream) so that the same answers give
// the same posterior whatever the policy; every answer updates it, consistent or not, and F is kept as
// with `feasible`. The final specification is then chosen by LearnerOptions::final_rule.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <vector>

#include "learning/feasible_space.h"
#include "learning/learner.h"
#include "learning/posterior.h"
#include "learning/problem.h"
#include "learning/query_selection.h"
#include "planner/weights.h"

namespace aplnav::learning {

struct SessionOptions {
  PolicyOptions policy;
  std::shared_ptr<const TaskChoice> task_choice;  // Algorithm 3's choice between tasks; nullptr: the
                                                  // policy's default (effective_task_choice)
  LearnerOptions learner;  // feasible (the paper's, the default) or bayes
  int iterations = 20;  // the query budget
  int sample = 5;       // |L'| of Algorithm 3; <= 0: all tasks
  std::uint64_t seed = 1;
  int jobs = 1;         // threads for Algorithm 3
  // per-iteration diagnostics (learning/diagnostics.h) after each answer, with this many sample weights
  // for the distinct paths left; 0: none (the session header records it only when on)
  int diagnostics = 0;
};

// The stream of derive_seed(SessionOptions::seed, .) that seeds the bayes learner's posterior.
inline constexpr std::uint64_t kPosteriorStream = 0x706f7374ull;

// Checks that the options fit together: a policy that needs a posterior runs with the bayes learner; the
// task choice maxscore with a policy that scores.
// @throws InputError saying what to change, or as checked_policy_name for an unregistered policy.
void check_session_options(const SessionOptions& options);

// The task choice Algorithm 3 uses: options.task_choice if set; else MaxScore for a policy that scores
// its candidates (volume, infogain); else nullptr (MaxTimeSaving, the paper's rule). Session headers
// name it when it is not the paper's rule.
std::shared_ptr<const TaskChoice> effective_task_choice(const SessionOptions& options);

// The user's answer: keep the current best path or take the alternative.
enum class Choice { kBest, kAlternative };
const char* to_string(Choice c);  // "best" | "alternative"

// One query: a task with its current best path and an alternative.
struct Query {
  int iteration = 0;  // 0-based
  int task = -1;
  PathInfo best;
  PathInfo alternative;
  Vertex alternative_weight;
  double time_saving_s = 0.0;
  std::vector<int> evaluated;
  bool widened = false;
  PolicyStats stats;
  std::optional<QueryPrediction> prediction;  // bayes learner: what the posterior expected of the answer
};

// What an answer did.
struct AnswerOutcome {
  HalfSpace halfspace;        // eq. 2 for the answer
  bool inconsistent = false;  // it would have emptied F and was set aside
  bool accepted = false;      // the alternative was chosen
  std::optional<PosteriorUpdate> posterior;  // bayes learner: what the answer did to the posterior
};

// How the bayes learner's final rule came out (Session::bayes_final).
struct BayesFinal {
  planner::Weights w;         // the specification
  int best_sample = -1;       // argmax: the index of w^ among the samples
  int answers_kept = 0;       // argmax: the answers w^ agrees with, the rows of R
};

class Session {
 public:
  // Computes w^0 and every task's P^0 (section 3.4), and with `bayes` draws the posterior's prior samples.
  // @throws InputError for a negative budget, k < 1, a policy name that is not registered, options that
  //   do not fit together (check_session_options) or bad posterior options.
  Session(const Problem& problem, SessionOptions options);

  const Problem& problem() const { return problem_; }
  const SessionOptions& options() const { return options_; }
  const FeasibleSpace& space() const { return space_; }
  const std::vector<TaskState>& tasks() const { return tasks_; }
  const planner::Weights& initial_weights() const { return w0_; }

  int iteration() const { return answered_; }  // queries answered so far
  bool converged() const { return converged_; }
  bool done() const { return converged_ || answered_ >= options_.iterations; }

  // Selects the next query (Algorithm 3), or returns nullopt and marks the session converged when no
  // task has a new alternative. A query must be answered before the next one is asked.
  // @pre !done() and no query pending.
  std::optional<Query> next_query();
  // Applies the answer to the pending query.
  // @pre a query is pending.
  AnswerOutcome answer(Choice choice);

  // The final specification: w_final = argmax 1.w over F (section 4.2.3) with `feasible`; with `bayes`
  // the final rule's (learning/learner.h). The argmax holds every row strictly
  // (FeasibleSpace::maximize_strict), so that under w_final the preferred path of every kept answer
  // costs strictly less than the one it was preferred to, exactly as the planner compares costs.
  planner::Weights final_weights();
  // The rows the last final_weights() (or bayes_final() with argmax) could not hold strictly:
  // normally 0 (see FeasibleSpace::maximize_strict).
  int final_not_strict() const { return final_not_strict_; }
  // w_t, the specification the final rule gives now (for per-iteration diagnostics); the same as
  // final_weights(). One LP (feasible, bayes argmax) or a mean over the samples.
  planner::Weights current_weights() { return final_weights(); }
  // The bayes learner's final rule with its details.
  // @pre options().learner.bayes()
  BayesFinal bayes_final();

  // A size of what is still possible (for per-iteration diagnostics): with `feasible` the width of F
  // (feasible_width); with `bayes` the posterior's spread (Posterior::spread). Both are 1 before any
  // answer and fall towards 0, but they measure different things and are not comparable.
  double remaining_size();
  // The width of F along the normalised sum direction c_k = 1 / (u_k - l_k) (fixed weights left out),
  // (max c.w - min c.w over F) divided by the box's, i.e. by the number of free weights: 1 for the box,
  // 0 when F is a point or a face orthogonal to c. Two LPs. 0 without free weights.
  double feasible_width();
  // The bayes learner's posterior, nullptr with `feasible`.
  const Posterior* posterior() const { return posterior_ ? &*posterior_ : nullptr; }

  int accepted() const { return accepted_; }
  int inconsistent() const { return static_cast<int>(set_aside_.size()); }
  const std::vector<HalfSpace>& set_aside() const { return set_aside_; }
  // Share of iterations whose alternative was chosen (alpha_all), and share of the tasks asked at
  // least once whose alternative was chosen at least once (alpha_tasks); 0 before any answer.
  double alpha_all() const;
  double alpha_tasks() const;

 private:
  const Problem& problem_;
  SessionOptions options_;
  FeasibleSpace space_;
  planner::Weights w0_;
  std::vector<TaskState> tasks_;
  std::mt19937_64 rng_;
  std::optional<Query> pending_;
  int answered_ = 0;
  int accepted_ = 0;
  bool converged_ = false;
  std::vector<HalfSpace> set_aside_;
  std::optional<Posterior> posterior_;
  int final_not_strict_ = 0;
};

// The optimal paths of all tasks of a problem for w, on `jobs` threads, in task order.
std::vector<PathInfo> all_optimal_paths(const Problem& problem, const planner::Weights& w, int jobs);

}  // namespace aplnav::learning
