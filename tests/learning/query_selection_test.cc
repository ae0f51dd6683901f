// Tests of Algorithm 3 (learning/query_selection.h).
#include "learning/query_selection.h"

#include <catch2/catch.hpp>

#include "learning/random.h"
#include "learning/session.h"
#include "tests/learning/enumerated_problem.h"
#include "worlds/errors.h"

using namespace aplnav::learning;
using aplnav::learning::testing::EnumeratedProblem;

namespace {

std::vector<TaskState> initial_states(const Problem& p, FeasibleSpace& f) {
  std::vector<TaskState> out;
  const Eigen::VectorXd w0 = p.initial_weights();
  for (int t = 0; t < p.num_tasks(); ++t) {
    TaskState s;
    s.best = p.optimal_path(t, w0);
    s.best_weight = f.box_corner(w0);
    s.shown.push_back(s.best);
    out.push_back(s);
  }
  return out;
}

const std::vector<std::pair<int, int>> kTasks{{0, 11}, {11, 0}, {3, 8}, {8, 3}, {1, 10}, {10, 1}, {4, 7}};

}  // namespace

TEST_CASE("query selection: exact Algorithm 3 asks the task whose alternative saves the most time") {
  for (const std::string& name : policy_names()) {
    // the scoring policies choose by their score, tested below
    if (policy_scores(name)) continue;
    EnumeratedProblem problem(4, 3, 6, 3, kTasks);
    FeasibleSpace f(problem.lower(), problem.upper());
    const auto states = initial_states(problem, f);
    SelectionOptions opt;
    opt.policy.name = name;
    opt.sample = 0;
    std::mt19937_64 rng(1);
    const auto choice = select_query(problem, f, states, opt, rng, 42);
    REQUIRE(choice);
    INFO("policy " << name);
    const auto policy = make_policy(opt.policy);
    // every task's own proposal, by hand
    double best_saving = -1e300;
    int best_task = -1;
    for (int t = 0; t < problem.num_tasks(); ++t) {
      LpCache cache;
      TaskView view{{&states[static_cast<std::size_t>(t)].shown[0]}, &states[static_cast<std::size_t>(t)].best_weight};
      const PathFn path_of = [&](const Eigen::VectorXd& w) { return problem.optimal_path(t, w); };
      const auto c = policy->propose(f, cache, view, path_of, derive_seed(42, static_cast<std::uint64_t>(t)));
      if (c.empty()) continue;
      const double saving = states[static_cast<std::size_t>(t)].best.time_s - c[0].path.time_s;
      if (saving > best_saving) {
        best_saving = saving;
        best_task = t;
      }
    }
    CHECK(choice->task == best_task);
    CHECK(choice->time_saving_s == Approx(best_saving));
    CHECK(choice->evaluated.size() == kTasks.size());
    CHECK_FALSE(choice->widened);
  }
}

TEST_CASE("query selection: the choice does not depend on the number of threads") {
  EnumeratedProblem problem(4, 3, 8, 3, kTasks);
  for (const int sample : {0, 3}) {
    std::vector<int> tasks, searches, lps;
    std::vector<Eigen::VectorXd> weights;
    for (const int jobs : {1, 2, 3, 7}) {
      FeasibleSpace f(problem.lower(), problem.upper());
      const auto states = initial_states(problem, f);
      SelectionOptions opt;
      opt.sample = sample;
      opt.jobs = jobs;
      std::mt19937_64 rng(5);
      const auto c = select_query(problem, f, states, opt, rng, 9);
      REQUIRE(c);
      tasks.push_back(c->task);
      searches.push_back(c->stats.path_searches);
      lps.push_back(c->stats.lp_queries);
      weights.push_back(c->alternative.vertex.w);
    }
    for (std::size_t i = 1; i < tasks.size(); ++i) {
      CHECK(tasks[i] == tasks[0]);
      CHECK(weights[i] == weights[0]);
      CHECK(searches[i] == searches[0]);
      CHECK(lps[i] == lps[0]);
    }
  }
}

TEST_CASE("query selection: with L' only the sampled tasks are evaluated") {
  EnumeratedProblem problem(4, 3, 8, 3, kTasks);
  FeasibleSpace f(problem.lower(), problem.upper());
  const auto states = initial_states(problem, f);
  SelectionOptions opt;
  opt.sample = 3;
  std::mt19937_64 rng(11);
  for (int round = 0; round < 10; ++round) {
    const auto c = select_query(problem, f, states, opt, rng, static_cast<std::uint64_t>(round));
    REQUIRE(c);
    CHECK(c->evaluated.size() == 3);
    CHECK(std::is_sorted(c->evaluated.begin(), c->evaluated.end()));
    if (!c->widened) CHECK(std::binary_search(c->evaluated.begin(), c->evaluated.end(), c->task));
  }
}

TEST_CASE("query selection: when L' has no alternative the other tasks are searched") {
  // tasks from a vertex to itself have one path only: nothing to ask
  EnumeratedProblem problem(4, 3, 3, 3, {{0, 0}, {5, 5}, {6, 6}, {0, 11}});
  FeasibleSpace f(problem.lower(), problem.upper());
  const auto states = initial_states(problem, f);
  SelectionOptions opt;
  opt.sample = 1;
  int widened = 0;
  for (std::uint64_t seed = 0; seed < 12; ++seed) {
    std::mt19937_64 rng(seed);
    const auto c = select_query(problem, f, states, opt, rng, seed);
    REQUIRE(c);
    CHECK(c->task == 3);
    widened += c->widened;
  }
  CHECK(widened > 0);
  // and with no task left to ask, nothing is chosen
  EnumeratedProblem trivial(4, 3, 3, 3, {{0, 0}, {5, 5}});
  FeasibleSpace g(trivial.lower(), trivial.upper());
  std::mt19937_64 rng(1);
  CHECK_FALSE(select_query(trivial, g, initial_states(trivial, g), opt, rng, 1));
}

namespace {

// A choice between tasks that asks the alternative saving the least time, and remembers what it saw.
class LeastTimeSaving : public TaskChoice {
 public:
  std::string name() const override { return "leasttimesaving"; }
  std::optional<std::size_t> choose(const std::vector<TaskAlternative>& alternatives) const override {
    // the candidates live only during the selection: their path times are kept, not the pointers
    seen = alternatives;
    candidate_time_s.clear();
    for (const TaskAlternative& a : alternatives) candidate_time_s.push_back(a.candidate->path.time_s);
    std::size_t least = 0;
    for (std::size_t i = 1; i < alternatives.size(); ++i) {
      if (alternatives[i].time_saving_s < alternatives[least].time_saving_s) least = i;
    }
    return least;
  }
  mutable std::vector<TaskAlternative> seen;  // `candidate` dangles once select_query has returned
  mutable std::vector<double> candidate_time_s;
};

// A choice that never asks, counting how often it was asked to choose.
class AskNothing : public TaskChoice {
 public:
  std::string name() const override { return "asknothing"; }
  std::optional<std::size_t> choose(const std::vector<TaskAlternative>&) const override {
    ++calls;
    return std::nullopt;
  }
  mutable int calls = 0;
};

TaskAlternative alternative(int task, double saving) {
  TaskAlternative a;
  a.task = task;
  a.time_saving_s = saving;
  return a;
}

// An alternative whose candidate carries `score`.
TaskAlternative scored(int task, const Candidate& c) {
  TaskAlternative a;
  a.task = task;
  a.candidate = &c;
  return a;
}

}  // namespace

TEST_CASE("task choice: the paper's rule takes the most time saved, ties to the first listed") {
  const MaxTimeSaving rule;
  CHECK(rule.name() == "maxtimesaving");
  CHECK(rule.choose({alternative(0, 1.0)}) == std::optional<std::size_t>(0));
  CHECK(rule.choose({alternative(0, 1.0), alternative(2, 3.0), alternative(4, 2.0)}) == std::optional<std::size_t>(1));
  // ties: the first task in L, and within a task its first candidate
  CHECK(rule.choose({alternative(1, 2.0), alternative(3, 5.0), alternative(3, 5.0), alternative(6, 5.0)}) ==
        std::optional<std::size_t>(1));
  // a negative saving (the alternative is slower) is still an alternative
  CHECK(rule.choose({alternative(0, -4.0), alternative(1, -2.0)}) == std::optional<std::size_t>(1));
}

TEST_CASE("task choice: registered by name, the default is the paper's rule") {
  CHECK(task_choice_names() == std::vector<std::string>{"maxtimesaving", "maxscore"});
  CHECK(make_task_choice("maxtimesaving")->name() == "maxtimesaving");
  CHECK(make_task_choice("maxscore")->name() == "maxscore");
  CHECK_THROWS_WITH(make_task_choice("greedy"), Catch::Contains("'greedy'") && Catch::Contains("maxtimesaving or maxscore"));
  // no choice given and the paper's rule given explicitly choose alike
  EnumeratedProblem problem(4, 3, 6, 3, kTasks);
  for (const int sample : {0, 3}) {
    FeasibleSpace f(problem.lower(), problem.upper());
    const auto states = initial_states(problem, f);
    SelectionOptions by_default, explicit_rule;
    by_default.sample = explicit_rule.sample = sample;
    explicit_rule.task_choice = make_task_choice("maxtimesaving");
    std::mt19937_64 rng_a(3), rng_b(3);
    const auto a = select_query(problem, f, states, by_default, rng_a, 8);
    const auto b = select_query(problem, f, states, explicit_rule, rng_b, 8);
    REQUIRE(a);
    REQUIRE(b);
    CHECK(a->task == b->task);
    CHECK(a->alternative.vertex.w == b->alternative.vertex.w);
    CHECK(a->time_saving_s == b->time_saving_s);
    CHECK(a->evaluated == b->evaluated);
  }
}

TEST_CASE("task choice: a replacement is used, and sees every task's alternatives in task order") {
  EnumeratedProblem problem(4, 3, 6, 3, kTasks);
  FeasibleSpace f(problem.lower(), problem.upper());
  const auto states = initial_states(problem, f);
  const auto least = std::make_shared<LeastTimeSaving>();
  SelectionOptions opt;
  opt.sample = 0;
  opt.task_choice = least;
  std::mt19937_64 rng(1);
  const auto choice = select_query(problem, f, states, opt, rng, 42);
  REQUIRE(choice);
  // what it saw: one alternative per task that has one (k = 1), tasks ascending, savings as defined
  REQUIRE(least->seen.size() >= 2);
  double least_saving = 1e300;
  int least_task = -1;
  for (std::size_t i = 0; i < least->seen.size(); ++i) {
    const TaskAlternative& a = least->seen[i];
    if (i > 0) CHECK(a.task > least->seen[i - 1].task);
    REQUIRE(a.state == &states[static_cast<std::size_t>(a.task)]);
    CHECK(a.time_saving_s == a.state->best.time_s - least->candidate_time_s[i]);
    if (a.time_saving_s < least_saving) {
      least_saving = a.time_saving_s;
      least_task = a.task;
    }
  }
  CHECK(choice->task == least_task);
  CHECK(choice->time_saving_s == least_saving);
  // the paper's rule asks another task here
  SelectionOptions paper;
  paper.sample = 0;
  std::mt19937_64 rng2(1);
  const auto by_time = select_query(problem, f, states, paper, rng2, 42);
  REQUIRE(by_time);
  CHECK(by_time->time_saving_s > choice->time_saving_s);
}

TEST_CASE("task choice: a choice that asks nothing widens L' and then finds nothing to ask") {
  EnumeratedProblem problem(4, 3, 6, 3, kTasks);
  FeasibleSpace f(problem.lower(), problem.upper());
  const auto states = initial_states(problem, f);
  for (const int sample : {0, 2}) {
    SelectionOptions opt;
    opt.sample = sample;
    const auto nothing = std::make_shared<AskNothing>();
    opt.task_choice = nothing;
    std::mt19937_64 rng(1);
    CHECK_FALSE(select_query(problem, f, states, opt, rng, 42));
    // exact: asked once over all tasks; sampled: over L', then over the other tasks
    CHECK(nothing->calls == (sample == 0 ? 1 : 2));
  }
}

TEST_CASE("task choice: maxscore takes the highest score, ties to the first listed, and needs scores") {
  const MaxScore rule;
  const Candidate low({}, {}, 0.1), high({}, {}, 0.7), same({}, {}, 0.7), none({}, {});
  CHECK(rule.choose({scored(0, low)}) == std::optional<std::size_t>(0));
  CHECK(rule.choose({scored(0, low), scored(2, high), scored(3, same)}) == std::optional<std::size_t>(1));
  CHECK_THROWS_AS(rule.choose({scored(0, low), scored(1, none)}), aplnav::InternalError);
}

TEST_CASE("query selection: a scoring policy's query is the highest-scoring alternative of L', whatever the threads") {
  EnumeratedProblem problem(4, 3, 6, 3, kTasks);
  PosteriorOptions po;
  po.samples = 60;
  const Posterior posterior(problem.lower(), problem.upper(), po, 3);
  for (const std::string& name : policy_names()) {
    if (!policy_scores(name)) continue;
    INFO("policy " << name);
    std::vector<int> tasks;
    for (const int jobs : {1, 3}) {
      FeasibleSpace f(problem.lower(), problem.upper());
      const auto states = initial_states(problem, f);
      SelectionOptions opt;
      opt.policy.name = name;
      opt.sample = 0;
      opt.jobs = jobs;
      opt.posterior = &posterior;
      std::mt19937_64 rng(1);
      const auto choice = select_query(problem, f, states, opt, rng, 42);
      REQUIRE(choice);
      REQUIRE(choice->alternative.score);
      tasks.push_back(choice->task);

      // every task's own proposal, by hand: none scores higher, and the first of equals is asked
      const auto policy = make_policy(opt.policy);
      for (int t = 0; t < problem.num_tasks(); ++t) {
        const TaskState& s = states[static_cast<std::size_t>(t)];
        LpCache cache;
        const TaskView view({&s.shown[0]}, &s.best_weight, &s.best, &posterior);
        const PathFn path_of = [&](const Eigen::VectorXd& w) { return problem.optimal_path(t, w); };
        const auto c = policy->propose(f, cache, view, path_of, derive_seed(42, static_cast<std::uint64_t>(t)));
        if (c.empty()) continue;
        CHECK(*c[0].score <= *choice->alternative.score);
        if (t < choice->task) CHECK(*c[0].score < *choice->alternative.score);
        if (t == choice->task) CHECK(same_path(c[0].path, choice->alternative.path));
      }
    }
    CHECK(tasks[0] == tasks[1]);
    // without a posterior a policy that needs one cannot run
    if (!policy_needs_posterior(name)) continue;
    FeasibleSpace f(problem.lower(), problem.upper());
    SelectionOptions opt;
    opt.policy.name = name;
    std::mt19937_64 rng(1);
    CHECK_THROWS_WITH(select_query(problem, f, initial_states(problem, f), opt, rng, 1), Catch::Contains("--learner bayes"));
  }
}

TEST_CASE("query selection: maxregret with maxscore asks the task of largest regret, whatever the thread count") {
  EnumeratedProblem problem(4, 3, 6, 3, kTasks);
  FeasibleSpace f(problem.lower(), problem.upper());
  const auto states = initial_states(problem, f);
  SelectionOptions opt;
  opt.policy.name = "maxregret";
  opt.task_choice = make_task_choice("maxscore");
  opt.sample = 0;
  // every task's own proposal, by hand
  const auto policy = make_policy(opt.policy);
  double top = -1.0;
  int top_task = -1;
  for (int t = 0; t < problem.num_tasks(); ++t) {
    LpCache cache;
    TaskView view{{&states[static_cast<std::size_t>(t)].shown[0]}, &states[static_cast<std::size_t>(t)].best_weight};
    const PathFn path_of = [&](const Eigen::VectorXd& w) { return problem.optimal_path(t, w); };
    const auto c = policy->propose(f, cache, view, path_of, derive_seed(42, static_cast<std::uint64_t>(t)));
    if (!c.empty() && *c[0].score > top) {
      top = *c[0].score;
      top_task = t;
    }
  }
  REQUIRE(top > 0.0);
  for (const int jobs : {1, 2, 3}) {
    INFO("jobs " << jobs);
    opt.jobs = jobs;
    std::mt19937_64 rng(1);
    const auto choice = select_query(problem, f, states, opt, rng, 42);
    REQUIRE(choice);
    CHECK(choice->task == top_task);
    CHECK(*choice->alternative.score == top);
  }
}
