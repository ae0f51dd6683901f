// Algorithm 3: choose the task to ask about next. For each task of L (all tasks, or a random subset
// L' as in the study), the policy proposes an alternative weight; the task whose alternative saves the
// most time over its current best path, t(P^1) - t(P^2), is asked. Tasks are independent given F, so
// they are evaluated in parallel; the result does not depend on the number of threads.
//
// The last step, the choice between the evaluated tasks, is a replaceable TaskChoice; the paper's rule
// (MaxTimeSaving) is the default, and MaxScore (the policy's own score) the default of the policies that
// score their candidates (maxregret: the regret of keeping the best path; volume, infogain). Others are
// registered by name in the table of query_selection.cc (make_task_choice) so that a session log that
// names one can be read back.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "learning/feasible_space.h"
#include "learning/policy.h"
#include "learning/problem.h"

namespace aplnav::learning {

// The learner's state of one task.
struct TaskState {
  PathInfo best;                // P_i^best, the current best path
  Vertex best_weight;           // w_i^best, the weight it came from
  std::vector<PathInfo> shown;  // every path shown for the task, P^0 included (W_i as paths)
  int times_asked = 0;
  int times_accepted = 0;       // answers that chose the alternative
};

// One alternative Algorithm 3 may ask: a task of L with a weight the policy proposed for it.
struct TaskAlternative {
  int task = -1;
  const TaskState* state = nullptr;      // the task's learner state
  const Candidate* candidate = nullptr;  // the proposed weight and its optimal path
  double time_saving_s = 0.0;            // t(P^best) - t(P^alt) [s]
};

// The choice between the evaluated tasks of Algorithm 3: which alternative is asked. A description,
// immutable once made, so one choice serves every session and thread.
class TaskChoice {
 public:
  virtual ~TaskChoice() = default;
  // The name it is registered under; a session header records it unless it is the default.
  virtual std::string name() const = 0;
  // The index into `alternatives` of the one to ask, or nullopt to ask none of them (Algorithm 3 then
  // searches the tasks outside L', or finds nothing to ask). `alternatives` lists the tasks in ascending
  // order and each task's candidates in the order proposed.
  // @pre !alternatives.empty()
  virtual std::optional<std::size_t> choose(const std::vector<TaskAlternative>& alternatives) const = 0;
};

// The paper's rule, the default: the alternative that saves the most time; ties go to the one listed
// first (the task first in L, then its first candidate).
class MaxTimeSaving : public TaskChoice {
 public:
  static constexpr const char* kName = "maxtimesaving";
  std::string name() const override { return kName; }
  std::optional<std::size_t> choose(const std::vector<TaskAlternative>& alternatives) const override;
};

// The choice of the scoring policies (Policy::scores(): maxregret, volume, infogain), their default:
// the alternative of the highest Candidate::score (maxregret: the regret ratio of keeping the task's
// best path; volume removed; information gained); ties go to the one listed first. The policy's score
// replaces the time saved as Algorithm 3's criterion.
class MaxScore : public TaskChoice {
 public:
  static constexpr const char* kName = "maxscore";
  std::string name() const override { return kName; }
  // @throws InternalError if an alternative has no score (a policy that does not score).
  std::optional<std::size_t> choose(const std::vector<TaskAlternative>& alternatives) const override;
};

// The task choice registered as `name`.
// @throws InputError listing the registered names if `name` is none of them.
std::shared_ptr<const TaskChoice> make_task_choice(const std::string& name);
// The registered task choices, in the registry's order ("maxtimesaving", "maxscore").
std::vector<std::string> task_choice_names();

struct SelectionOptions {
  PolicyOptions policy;
  std::shared_ptr<const TaskChoice> task_choice;  // nullptr: MaxTimeSaving, the paper's rule (MaxScore for
                                                  // policies that score)
  int sample = 5;  // |L'|; <= 0 or >= the number of tasks: all tasks (exact Algorithm 3)
  int jobs = 1;    // threads
  const Posterior* posterior = nullptr;  // the bayes learner's, for the policies (TaskView::posterior)
};

struct QueryChoice {
  int task = -1;
  Candidate alternative;
  double time_saving_s = 0.0;  // t(P^1) - t(P^2)
  std::vector<int> evaluated;  // L' (or all tasks), ascending
  bool widened = false;        // nothing of L' was chosen, so the other tasks were searched as well
  PolicyStats stats;           // summed over the tasks evaluated
};

// Runs Algorithm 3 with the policy named by options.policy. L' is drawn from `rng` (one draw per call
// when sampling); the policy's seed for task i (the random policy draws from it) is
// derive_seed(iteration_seed, i). options.task_choice picks among the alternatives (by default the most
// time saved, or the highest score for a scoring policy; ties go to the task first in L (ascending
// index), and within a task (k > 1) to the candidate proposed first). If it picks none of L' (by
// default: L' has no alternative), the remaining tasks are searched before the session is called
// converged. Returns nullopt if the choice picks no alternative the policy can find.
// @throws InputError if options.policy names no registered policy, or one that needs a posterior while
//   options.posterior is nullptr.
std::optional<QueryChoice> select_query(const Problem& problem, FeasibleSpace& space,
                                        const std::vector<TaskState>& tasks, const SelectionOptions& options,
                                        std::mt19937_64& rng, std::uint64_t iteration_seed);

}  // namespace aplnav::learning
