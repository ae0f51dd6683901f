// Algorithm 3, in parallel over tasks (see query_selection.h).
#include "learning/query_selection.h"

#include <algorithm>
#include <condition_variable>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>

#include "learning/name_list.h"
#include "learning/random.h"
#include "worlds/errors.h"

namespace aplnav::learning {
namespace {

// The outcome of the policy for one task.
struct TaskResult {
  std::vector<Candidate> candidates;
  PolicyStats stats;
};

TaskResult evaluate_task(const Problem& problem, FeasibleSpace& space, LpCache& cache, const TaskState& state,
                         int task, const Policy& policy, const Posterior* posterior, std::uint64_t iteration_seed) {
  TaskResult r;
  TaskView view;
  for (const PathInfo& p : state.shown) view.shown.push_back(&p);
  view.best = &state.best_weight;
  view.best_path = &state.best;
  view.posterior = posterior;
  const PathFn path_of = [&problem, task](const Eigen::VectorXd& w) { return problem.optimal_path(task, w); };
  r.candidates = policy.propose(space, cache, view, path_of, derive_seed(iteration_seed, static_cast<std::uint64_t>(task)),
                                &r.stats);
  return r;
}

// The helper threads of query selection, kept for the life of the process: a thread keeps its
// per-thread path cache (learning/planner_problem.h, tens of MB of edge costs and trees on the
// facility) and its GLPK environment from one selection to the next. A thread started per selection
// (as before) began every selection with a cold cache and fresh memory, whose page faults made a
// posterior policy's selection over L' = 5 take 120-160 ms instead of 25 ms once the process had
// started and ended many threads (measured in bench/, BM_SelectQueryPosterior after BM_SelectQuery).
// Jobs are pure functions of their inputs (the caches only memoise), so which thread runs one never
// changes a result. Several callers may submit at once; helpers never submit, so nothing waits on
// itself.
class SelectionHelpers {
 public:
  static SelectionHelpers& instance() {
    static SelectionHelpers helpers;
    return helpers;
  }

  // Runs jobs[0] on the calling thread and the others on helper threads; returns when all are done.
  void run(const std::vector<std::function<void()>>& jobs) {
    if (jobs.empty()) return;
    struct Batch {
      std::mutex m;
      std::condition_variable done;
      std::size_t left = 0;
    } batch;
    batch.left = jobs.size() - 1;
    {
      std::lock_guard<std::mutex> lock(m_);
      while (threads_.size() < jobs.size() - 1) threads_.emplace_back([this] { loop(); });
      for (std::size_t i = 1; i < jobs.size(); ++i) {
        queue_.push_back([&batch, &job = jobs[i]] {
          job();
          std::lock_guard<std::mutex> l(batch.m);
          if (--batch.left == 0) batch.done.notify_one();
        });
      }
    }
    work_.notify_all();
    jobs[0]();
    std::unique_lock<std::mutex> l(batch.m);
    batch.done.wait(l, [&] { return batch.left == 0; });
  }

  ~SelectionHelpers() {
    {
      std::lock_guard<std::mutex> lock(m_);
      stop_ = true;
    }
    work_.notify_all();
    for (std::thread& t : threads_) t.join();
  }

 private:
  void loop() {
    for (;;) {
      std::function<void()> job;
      {
        std::unique_lock<std::mutex> lock(m_);
        work_.wait(lock, [this] { return stop_ || !queue_.empty(); });
        if (queue_.empty()) break;  // stopping
        job = std::move(queue_.front());
        queue_.pop_front();
      }
      job();  // jobs catch their own exceptions
    }
    release_thread_lp_memory();
  }

  std::mutex m_;
  std::condition_variable work_;
  std::deque<std::function<void()>> queue_;
  std::vector<std::thread> threads_;
  bool stop_ = false;
};

// The policy's candidates for every task in `list`, in list order, on `jobs` threads. Worker 0 is the
// calling thread with `space`; the others (helper threads) build their own copy of F (GLPK objects
// stay per thread).
std::vector<TaskResult> evaluate_tasks(const Problem& problem, FeasibleSpace& space, const std::vector<TaskState>& tasks,
                                       const std::vector<int>& list, const SelectionOptions& options,
                                       const Policy& policy, std::uint64_t iteration_seed) {
  std::vector<TaskResult> results(list.size());
  const int jobs = std::max(1, std::min<int>(options.jobs, static_cast<int>(list.size())));
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(jobs));

  // contiguous blocks: tasks that share a start (adjacent in the world's task order) share a worker,
  // and with it the cached shortest-path trees of that start
  auto work = [&](int worker, FeasibleSpace& f) {
    LpCache cache;
    const std::size_t begin = list.size() * static_cast<std::size_t>(worker) / static_cast<std::size_t>(jobs);
    const std::size_t end = list.size() * static_cast<std::size_t>(worker + 1) / static_cast<std::size_t>(jobs);
    for (std::size_t j = begin; j < end; ++j) {
      const int task = list[j];
      results[j] = evaluate_task(problem, f, cache, tasks[static_cast<std::size_t>(task)], task, policy,
                                 options.posterior, iteration_seed);
    }
  };
  if (jobs == 1) {
    try {
      work(0, space);
    } catch (...) {
      errors[0] = std::current_exception();
    }
  } else {
    std::vector<std::function<void()>> batch;
    batch.emplace_back([&] {
      try {
        work(0, space);
      } catch (...) {
        errors[0] = std::current_exception();
      }
    });
    for (int worker = 1; worker < jobs; ++worker) {
      batch.emplace_back([&, worker] {
        try {
          FeasibleSpace local(space.lower(), space.upper(), space.rows());
          work(worker, local);
        } catch (...) {
          errors[static_cast<std::size_t>(worker)] = std::current_exception();
        }
      });
    }
    SelectionHelpers::instance().run(batch);
  }
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
  return results;
}

// The (task, candidate) of `list` that `choice` picks, with the work summed over the tasks.
std::optional<QueryChoice> chosen_of(const TaskChoice& choice, const std::vector<TaskState>& tasks,
                                     const std::vector<int>& list, std::vector<TaskResult>& results) {
  // every alternative in task order, and where it lies in `results`
  std::vector<TaskAlternative> alternatives;
  std::vector<std::pair<std::size_t, std::size_t>> at;
  PolicyStats total;
  for (std::size_t j = 0; j < list.size(); ++j) {
    total.lp_queries += results[j].stats.lp_queries;
    total.path_searches += results[j].stats.path_searches;
    total.vertices_expanded += results[j].stats.vertices_expanded;
    total.scored += results[j].stats.scored;
    total.near_ties += results[j].stats.near_ties;
    total.exact_ties += results[j].stats.exact_ties;
    const TaskState& state = tasks[static_cast<std::size_t>(list[j])];
    for (std::size_t i = 0; i < results[j].candidates.size(); ++i) {
      const Candidate& c = results[j].candidates[i];
      alternatives.push_back(TaskAlternative{list[j], &state, &c, state.best.time_s - c.path.time_s});
      at.emplace_back(j, i);
    }
  }
  if (alternatives.empty()) return std::nullopt;

  // the pick
  const std::optional<std::size_t> pick = choice.choose(alternatives);
  if (!pick) return std::nullopt;
  APLNAV_DEMAND_MSG(*pick < alternatives.size(), "task choice " + choice.name() + " picked alternative " +
                                                     std::to_string(*pick) + " of " + std::to_string(alternatives.size()));
  QueryChoice out;
  out.task = alternatives[*pick].task;
  out.time_saving_s = alternatives[*pick].time_saving_s;
  out.alternative = std::move(results[at[*pick].first].candidates[at[*pick].second]);
  out.stats = total;
  return out;
}

// the registered task choices; the first is the default
struct TaskChoiceEntry {
  const char* name;
  std::shared_ptr<const TaskChoice> (*make)();
};
constexpr TaskChoiceEntry kTaskChoices[] = {
    {MaxTimeSaving::kName, []() -> std::shared_ptr<const TaskChoice> { return std::make_shared<MaxTimeSaving>(); }},
    {MaxScore::kName, []() -> std::shared_ptr<const TaskChoice> { return std::make_shared<MaxScore>(); }},
};

}  // namespace

std::optional<std::size_t> MaxTimeSaving::choose(const std::vector<TaskAlternative>& alternatives) const {
  std::optional<std::size_t> best;
  for (std::size_t i = 0; i < alternatives.size(); ++i) {
    if (!best || alternatives[i].time_saving_s > alternatives[*best].time_saving_s) best = i;
  }
  return best;
}

std::optional<std::size_t> MaxScore::choose(const std::vector<TaskAlternative>& alternatives) const {
  std::optional<std::size_t> best;
  for (std::size_t i = 0; i < alternatives.size(); ++i) {
    const std::optional<double>& score = alternatives[i].candidate->score;
    APLNAV_DEMAND_MSG(score.has_value(), "task choice maxscore met an alternative without a score (task " +
                                             std::to_string(alternatives[i].task) + "); its policy does not score");
    if (!best || *score > *alternatives[*best].candidate->score) best = i;
  }
  return best;
}

std::vector<std::string> task_choice_names() {
  std::vector<std::string> names;
  for (const TaskChoiceEntry& e : kTaskChoices) names.emplace_back(e.name);
  return names;
}

std::shared_ptr<const TaskChoice> make_task_choice(const std::string& name) {
  for (const TaskChoiceEntry& e : kTaskChoices) {
    if (name == e.name) return e.make();
  }
  throw InputError("unknown task choice '" + name + "'; use " + name_list(task_choice_names()));
}

std::optional<QueryChoice> select_query(const Problem& problem, FeasibleSpace& space,
                                        const std::vector<TaskState>& tasks, const SelectionOptions& options,
                                        std::mt19937_64& rng, std::uint64_t iteration_seed) {
  const int n = static_cast<int>(tasks.size());
  if (n == 0 || space.dim() == 0) return std::nullopt;

  // the policy, one for every worker, and the choice between tasks
  const std::unique_ptr<Policy> policy = make_policy(options.policy);
  if (policy->needs_posterior() && !options.posterior) {
    throw InputError("policy " + policy->name() + " needs the Bayesian learner's posterior over the weights; run it "
                     "with --learner bayes");
  }
  const MaxTimeSaving paper_rule;
  const MaxScore score_rule;
  const TaskChoice& choice_rule =
      options.task_choice ? *options.task_choice : (policy->scores() ? static_cast<const TaskChoice&>(score_rule) : paper_rule);

  // L: a random subset of the tasks, or all of them
  std::vector<int> list;
  const bool sampling = options.sample > 0 && options.sample < n;
  if (sampling) {
    list = sample_indices(rng, n, options.sample);
  } else {
    for (int i = 0; i < n; ++i) list.push_back(i);
  }
  std::vector<TaskResult> results = evaluate_tasks(problem, space, tasks, list, options, *policy, iteration_seed);
  std::optional<QueryChoice> choice = chosen_of(choice_rule, tasks, list, results);
  if (choice) {
    choice->evaluated = list;
    return choice;
  }
  if (!sampling) return std::nullopt;

  // nothing in L' chosen: search the other tasks before calling the session converged
  std::vector<int> rest;
  for (int i = 0; i < n; ++i) {
    if (!std::binary_search(list.begin(), list.end(), i)) rest.push_back(i);
  }
  results = evaluate_tasks(problem, space, tasks, rest, options, *policy, iteration_seed);
  choice = chosen_of(choice_rule, tasks, rest, results);
  if (choice) {
    choice->evaluated = list;
    choice->widened = true;
  }
  return choice;
}

}  // namespace aplnav::learning
