// The baselines of a session's final record (learning/session_log.h): the no-learning specification
// (the final rule with zero answers), the w*-optimal one and the hidden-cost excesses, each recomputed
// here by brute force over every simple path of the enumerated test problems, independently of the
// session's own searches and of user_best_paths().
#include <algorithm>
#include <cmath>
#include <limits>

#include <catch2/catch.hpp>

#include "learning/session_log.h"
#include "learning/users.h"
#include "tests/learning/enumerated_problem.h"

using namespace aplnav;
using namespace aplnav::learning;
using aplnav::learning::testing::EnumeratedProblem;
using aplnav::learning::testing::hidden_weight;

namespace {

// The path of least phi . w + t of a task, by enumeration; ties to the fewer edges, then the smaller
// edge list (the order the problem's own search breaks them in, so that the same path is meant).
const PathInfo& brute_optimal(const EnumeratedProblem& p, int task, const Eigen::VectorXd& w) {
  const PathInfo* best = nullptr;
  double best_cost = 0.0;
  for (const PathInfo& path : p.all_paths(task)) {
    double c = path.time_s;
    for (int k = 0; k < static_cast<int>(path.phi.size()); ++k) c += path.phi[static_cast<std::size_t>(k)] * w[k];
    if (!best || c < best_cost - 1e-9 ||
        (std::abs(c - best_cost) <= 1e-9 &&
         (path.edges.size() < best->edges.size() || (path.edges.size() == best->edges.size() && path.edges < best->edges)))) {
      best = &path;
      best_cost = c;
    }
  }
  return *best;
}

// The user's least own cost over every path of a task.
double brute_user_optimum(const EnumeratedProblem& p, const User& user, int task) {
  double best = std::numeric_limits<double>::infinity();
  for (const PathInfo& path : p.all_paths(task)) best = std::min(best, *user.cost(path, p));
  return best;
}

// The mean over tasks of the user's cost of the w-optimal path over its optimum, minus 1.
double brute_excess(const EnumeratedProblem& p, const User& user, const Eigen::VectorXd& w) {
  double sum = 0.0;
  for (int t = 0; t < p.num_tasks(); ++t) {
    sum += *user.cost(brute_optimal(p, t, w), p) / brute_user_optimum(p, user, t) - 1.0;
  }
  return sum / p.num_tasks();
}

SessionOptions options(std::uint64_t seed) {
  SessionOptions o;
  o.iterations = 6;
  o.sample = 2;
  o.seed = seed;
  return o;
}

}  // namespace

TEST_CASE("baselines: no-learning is the box's argmax of 1.w, its metrics and excesses match a brute-force recomputation") {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    for (const char* kind : {"sim", "noisy"}) {
      INFO("seed " << seed << ", user " << kind);
      EnumeratedProblem problem(4, 3, seed, 2, {{0, 11}, {11, 0}, {3, 8}, {8, 3}});
      const Eigen::VectorXd w_star = hidden_weight(problem, seed);
      auto user = make_simulated_user(kind, w_star, SimulatedUserParams{0.5}, seed);
      const SessionReport r = run_session(problem, options(seed), *user, {{"world", "grid"}}, RunOptions{});

      // with zero answers F is the box, whose argmax of 1.w is every weight at its upper bound
      // (penalties at u_k, rewards at 0)
      REQUIRE(r.w_no_learning.size() == problem.dim());
      for (int k = 0; k < problem.dim(); ++k) CHECK(r.w_no_learning[k] == problem.constraints()[k].upper);

      // its metrics, and the w*-optimal specification's, as the problem computes them for those weights
      CHECK(r.no_learning.time_ratio_task == Approx(problem.metrics(problem.upper()).time_ratio_task));
      CHECK(r.no_learning.entropy_ratio == Approx(problem.metrics(problem.upper()).entropy_ratio));
      REQUIRE(r.has_w_star_metrics);
      CHECK(r.w_star.time_ratio_task == Approx(problem.metrics(w_star).time_ratio_task));

      // the excesses against the user's optimum over every path (for these users the w*-optimal path)
      REQUIRE(r.has_hidden);
      CHECK(r.hidden_reference_exact);
      CHECK(r.hidden_excess_initial == Approx(brute_excess(problem, *user, problem.initial_weights())).margin(1e-12));
      CHECK(r.hidden_excess_no_learning == Approx(brute_excess(problem, *user, problem.upper())).margin(1e-12));
      CHECK(r.hidden_excess_final == Approx(brute_excess(problem, *user, r.w_final)).margin(1e-12));
      CHECK(brute_excess(problem, *user, w_star) == Approx(0.0).margin(1e-12));
    }
  }
}

TEST_CASE("baselines: for a rule-level user the reference is an upper bound on the optimum, and no w*-optimal spec is claimed") {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    INFO("seed " << seed);
    EnumeratedProblem problem(4, 3, seed, 2, {{0, 11}, {11, 0}, {3, 8}, {8, 3}});
    const Eigen::VectorXd w_star =
        draw_simulated_user_weights("rule", problem.constraints(), 0.5, seed);
    auto user = make_simulated_user("rule", w_star, SimulatedUserParams{}, seed);
    const SessionReport r = run_session(problem, options(seed), *user, {{"world", "grid"}}, RunOptions{});
    REQUIRE(r.has_hidden);
    CHECK_FALSE(r.has_w_star_metrics);
    CHECK_FALSE(r.final_record["metrics"].contains("w_star"));
    // the reference paths cost at least the true optimum, so the reported excess is at most the true one
    CHECK(r.hidden_excess_initial <= brute_excess(problem, *user, problem.initial_weights()) + 1e-12);
    CHECK(r.hidden_excess_no_learning <= brute_excess(problem, *user, problem.upper()) + 1e-12);
    CHECK(r.hidden_excess_final <= brute_excess(problem, *user, r.w_final) + 1e-12);
    CHECK(r.hidden_excess_final >= -1e-12);
  }
}
