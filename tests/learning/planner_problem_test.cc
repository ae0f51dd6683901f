// Tests of the learner's problem on the planner (learning/planner_problem.h), on the tiny world.
#include "learning/planner_problem.h"

#include <map>
#include <random>
#include <thread>

#include <catch2/catch.hpp>

#include "learning/session.h"
#include "learning/users.h"
#include "planner/scenario.h"
#include "tests/planner/exact_oracle.h"
#include "worlds/rules.h"
#include "worlds/world.h"

using namespace aplnav;
using namespace aplnav::learning;

namespace {

planner::Scenario tiny_scenario() {
  planner::ScenarioOptions o;
  o.world = std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny";
  o.rules_path = std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny/rules.yaml";
  return planner::Scenario::load(o);
}

struct Tiny {
  planner::Scenario scenario = tiny_scenario();
  const planner::LatticeGraph& graph = scenario.graph();
  const planner::ConstraintSet& constraints = scenario.constraints();
  planner::MetricsBaseline baseline = planner::compute_baseline(graph, {});
};

// Random weights inside the bounds.
Eigen::VectorXd random_weights(const Problem& p, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::VectorXd w(p.dim());
  for (int k = 0; k < p.dim(); ++k) {
    const ConstraintInfo& c = p.constraints()[static_cast<std::size_t>(k)];
    // penalties mostly small, sometimes at the bound
    w[k] = c.penalty ? (u(rng) < 0.2 ? c.upper : 5.0 * u(rng)) : c.lower * u(rng);
  }
  return w;
}

}  // namespace

TEST_CASE("planner problem: tasks and constraints come from the graph and the constraint set") {
  Tiny t;
  const PlannerProblem p(t.scenario, t.baseline);
  CHECK(p.num_tasks() == static_cast<int>(t.graph.tasks().size()));
  CHECK(p.num_tasks() == 6);
  REQUIRE(p.dim() == t.constraints.size());
  for (int k = 0; k < p.dim(); ++k) {
    CHECK(p.constraints()[static_cast<std::size_t>(k)].id == t.constraints[k].id);
    CHECK(p.constraints()[static_cast<std::size_t>(k)].lower == t.constraints[k].lower);
    CHECK(p.constraints()[static_cast<std::size_t>(k)].upper == t.constraints[k].upper);
    CHECK(p.constraints()[static_cast<std::size_t>(k)].penalty == (t.constraints[k].kind == planner::ConstraintKind::kPenalty));
  }
  // w^0: penalties at u, rewards at l
  const planner::Weights w0 = t.constraints.initial_weights();
  const Eigen::VectorXd mine = p.initial_weights();
  for (int k = 0; k < p.dim(); ++k) CHECK(mine[k] == w0[k]);
}

TEST_CASE("planner problem: paths read off cached trees equal the planner's targeted search") {
  Tiny t;
  const PlannerProblem p(t.scenario, t.baseline);
  std::mt19937_64 rng(3);
  planner::SearchWorkspace ws;
  for (int round = 0; round < 12; ++round) {
    const Eigen::VectorXd w = round == 0 ? p.initial_weights() : random_weights(p, rng);
    for (int task = 0; task < p.num_tasks(); ++task) {
      const planner::GraphTask& gt = t.graph.tasks()[static_cast<std::size_t>(task)];
      const auto expected = planner::shortest_path(t.graph, t.constraints, w, gt.source, gt.target, ws);
      REQUIRE(expected);
      // twice: the second answer comes from the cache
      for (int again = 0; again < 2; ++again) {
        const PathInfo got = p.optimal_path(task, w);
        CHECK(got.edges == expected->edges);
        CHECK(got.vertices == expected->vertices);
        CHECK(got.phi == expected->phi);
        CHECK(got.time_s == Approx(expected->time_s));
        CHECK(path_cost(got, w) == Approx(expected->cost));
      }
    }
  }
}

TEST_CASE("planner problem: threads get the same paths") {
  Tiny t;
  const PlannerProblem p(t.scenario, t.baseline);
  std::mt19937_64 rng(5);
  std::vector<Eigen::VectorXd> weights;
  for (int i = 0; i < 8; ++i) weights.push_back(random_weights(p, rng));
  std::vector<std::vector<int>> a, b;
  auto run = [&](std::vector<std::vector<int>>& out) {
    for (const auto& w : weights)
      for (int task = 0; task < p.num_tasks(); ++task) out.push_back(p.optimal_path(task, w).edges);
  };
  std::thread other([&] { run(b); });
  run(a);
  other.join();
  CHECK(a == b);
}

TEST_CASE("planner problem: metrics are the planner's") {
  Tiny t;
  const PlannerProblem p(t.scenario, t.baseline);
  const Eigen::VectorXd w0 = p.initial_weights();
  const SpecMetrics m = p.metrics(w0);
  const planner::Metrics expected = planner::compute_metrics(t.graph, t.constraints, t.constraints.initial_weights(), t.baseline);
  CHECK(m.time_ratio_task == Approx(expected.time_ratio_task));
  CHECK(m.time_ratio_global == Approx(expected.time_ratio_global));
  CHECK(m.entropy_ratio == Approx(expected.entropy_ratio));
  // without the global ratio it is undefined, not zero
  planner::MetricsOptions no_global;
  no_global.global = false;
  const PlannerProblem q(t.scenario, t.baseline, no_global);
  CHECK(std::isnan(q.metrics(w0).time_ratio_global));
}

TEST_CASE("planner problem: a session on the tiny world keeps w* feasible and converges") {
  Tiny t;
  const PlannerProblem p(t.scenario, t.baseline);
  Eigen::VectorXd w_star(p.dim());
  for (int k = 0; k < p.dim(); ++k) {
    const ConstraintInfo& c = p.constraints()[static_cast<std::size_t>(k)];
    w_star[k] = c.penalty ? 0.7 + 0.3 * k : 0.5 * c.lower;
  }
  LinearUser user(w_star);
  SessionOptions o;
  o.iterations = 60;
  o.sample = 0;
  o.policy.i_max = 0;
  Session s(p, o);
  std::vector<double> cost;
  for (const TaskState& task : s.tasks()) cost.push_back(path_cost(task.best, w_star));
  while (!s.done()) {
    const auto q = s.next_query();
    if (!q) break;
    s.answer(user.choose(*q, p));
    CHECK(s.space().contains(w_star));
    for (std::size_t i = 0; i < cost.size(); ++i) {
      const double now = path_cost(s.tasks()[i].best, w_star);
      CHECK(now <= cost[i] + 1e-9);
      cost[i] = now;
    }
  }
  CHECK(s.converged());
  CHECK(s.iteration() > 0);
  // converged: every best path is optimal under w*
  for (int task = 0; task < p.num_tasks(); ++task)
    CHECK(path_cost(s.tasks()[static_cast<std::size_t>(task)].best, w_star) ==
          Approx(path_cost(p.optimal_path(task, w_star), w_star)).epsilon(1e-9));
}

namespace {

// One answered query of a session, as the test recomputes it.
struct Answered {
  int task = -1;
  PathInfo preferred, rejected;
  HalfSpace halfspace;
  bool set_aside = false;
};

// Runs a session of `policy` with the simulated user `user_name` (w* drawn from seed) and returns its
// answers; checks on the way that no query shows two paths with equal features and time, nor an
// alternative with the features and time of a path shown before for its task.
std::vector<Answered> run_checked(const PlannerProblem& problem, Session& session, const std::string& user_name,
                                  std::uint64_t seed, int& queries) {
  const planner::Weights w_star = draw_simulated_user_weights(user_name, problem.constraints(), 1.0, seed);
  SimulatedUserParams params;
  std::unique_ptr<User> user = make_simulated_user(user_name, w_star, params, seed + 1);
  std::vector<std::vector<PathInfo>> shown(static_cast<std::size_t>(problem.num_tasks()));
  for (int t = 0; t < problem.num_tasks(); ++t) shown[static_cast<std::size_t>(t)] = session.tasks()[static_cast<std::size_t>(t)].shown;
  std::vector<Answered> out;
  while (!session.done()) {
    const auto q = session.next_query();
    if (!q) break;
    ++queries;
    INFO("query " << q->iteration << " task " << q->task);
    REQUIRE_FALSE(same_features(q->best, q->alternative));
    for (const PathInfo& p : shown[static_cast<std::size_t>(q->task)]) REQUIRE_FALSE(same_features(p, q->alternative));
    shown[static_cast<std::size_t>(q->task)].push_back(q->alternative);
    const Choice c = user->choose(*q, problem);
    const AnswerOutcome o = session.answer(c);
    const bool take = c == Choice::kAlternative;
    out.push_back({q->task, take ? q->alternative : q->best, take ? q->best : q->alternative, o.halfspace, o.inconsistent});
  }
  return out;
}

}  // namespace

TEST_CASE("planner problem: under w_final every kept answer's preferred path costs strictly less, exactly, and "
          "no query shows two paths of equal features and time") {
  namespace ex = aplnav::testing::exact;
  Tiny t;
  const PlannerProblem problem(t.scenario, t.baseline);
  int queries = 0, kept_total = 0, tasks_checked = 0, best_still_chosen = 0;
  for (const std::string& policy : policy_names()) {
    for (const std::string user : {"sim", "noisy"}) {
      for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        INFO("policy " << policy << ", user " << user << ", seed " << seed);
        SessionOptions o;
        o.policy.name = policy;
        o.iterations = 12;
        o.sample = 0;
        o.seed = seed;
        if (policy_needs_posterior(policy)) {
          o.learner.model = LearnerModel::kBayes;
          o.learner.posterior.samples = 60;
        }
        Session session(problem, o);
        const std::vector<Answered> answers = run_checked(problem, session, user, 100 * seed + 7, queries);
        const planner::Weights w = session.final_weights();
        REQUIRE(session.final_not_strict() == 0);

        // the answers the final rule keeps: F's rows, or with bayes those the best-explaining sample agrees with
        std::vector<const Answered*> kept;
        if (session.posterior()) {
          const planner::Weights w_hat = session.posterior()->sample(session.bayes_final().best_sample);
          for (const Answered& a : answers) {
            if (a.halfspace.a.dot(w_hat) <= a.halfspace.b) kept.push_back(&a);
          }
        } else {
          for (const Answered& a : answers) {
            if (!a.set_aside) kept.push_back(&a);
          }
        }

        // exact costs under w_final, from the graph's times and the constraints' edge lists
        const std::vector<ex::Rational> cost = ex::edge_costs(t.graph, t.constraints, w);
        std::map<int, ex::Reference> refs;
        for (const Answered* a : kept) {
          ++kept_total;
          REQUIRE(ex::path_cost(cost, a->preferred.edges) < ex::path_cost(cost, a->rejected.edges));
          // the planner's choice for the task is optimal, exactly, and never the rejected path
          const int source = t.graph.tasks()[static_cast<std::size_t>(a->task)].source;
          const int target = t.graph.tasks()[static_cast<std::size_t>(a->task)].target;
          if (!refs.count(source)) refs.emplace(source, ex::bellman_ford(t.graph, cost, source));
          const PathInfo chosen = problem.optimal_path(a->task, w);
          const ex::Reference& ref = refs.at(source);
          REQUIRE(ex::path_cost(cost, chosen.edges) == ref.cost[static_cast<std::size_t>(target)]);
          REQUIRE(static_cast<int>(chosen.edges.size()) == ref.hops[static_cast<std::size_t>(target)]);
          REQUIRE_FALSE(same_path(chosen, a->rejected));
        }
        // how often a task's final best path is still the planner's choice (not required: w_final is one
        // point of F, and another path may be optimal there)
        for (int task = 0; task < problem.num_tasks(); ++task) {
          const TaskState& s = session.tasks()[static_cast<std::size_t>(task)];
          if (s.times_asked == 0) continue;
          ++tasks_checked;
          best_still_chosen += same_path(problem.optimal_path(task, w), s.best);
        }
      }
    }
  }
  WARN("queries " << queries << ", kept answers " << kept_total << ", asked tasks whose best path is w_final's choice "
                  << best_still_chosen << " of " << tasks_checked);
  CHECK(kept_total > 100);
}
