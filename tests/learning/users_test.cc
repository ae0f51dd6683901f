// Tests of the users (learning/users.h): one battery over every registered simulated user model (OMPL's
// StateSpaceTest), then each model and the terminal user.
#include "learning/users.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <catch2/catch.hpp>

#include "learning/study.h"
#include "tests/learning/enumerated_problem.h"
#include "worlds/errors.h"

using namespace aplnav::learning;
namespace planner = aplnav::planner;
using aplnav::learning::testing::EnumeratedProblem;
using aplnav::learning::testing::hidden_weight;

namespace {

// A query between two paths of a problem's first task.
Query make_query(const PathInfo& best, const PathInfo& alt) {
  Query q;
  q.task = 0;
  q.best = best;
  q.alternative = alt;
  return q;
}

PathInfo path(double time, std::vector<int> phi, int id) {
  PathInfo p;
  p.time_s = time;
  p.phi = std::move(phi);
  p.edges = {id};
  p.hash = hash_edges(p.edges);
  return p;
}

// A problem that is only its constraints, for costs of hand-made paths: a two-way road "lane" (two
// rewards, two wrong-way penalties), an avoid zone "yard" and a speed limit "dock".
class ConstraintsOnly : public Problem {
 public:
  ConstraintsOnly() {
    add("lane.fwd.reward", "lane", false, "two_way_road");
    add("lane.fwd.penalty", "lane", true, "two_way_road");
    add("lane.back.reward", "lane", false, "two_way_road");
    add("lane.back.penalty", "lane", true, "two_way_road");
    add("yard.penalty", "yard", true, "avoid");
    add("dock.penalty", "dock", true, "speed_limit");
  }
  int num_tasks() const override { return 1; }
  std::string task_name(int) const override { return "a->b"; }
  const std::vector<ConstraintInfo>& constraints() const override { return c_; }
  PathInfo optimal_path(int, const planner::Weights&) const override { return {}; }
  SpecMetrics metrics(const planner::Weights&) const override { return {}; }

 private:
  void add(const std::string& id, const std::string& rule, bool penalty, const std::string& kind) {
    ConstraintInfo c;
    c.id = id;
    c.rule_id = rule;
    c.penalty = penalty;
    c.lower = penalty ? 0.0 : -0.99;
    c.upper = penalty ? 1e5 : 0.0;
    c.rule_kind = kind;
    c_.push_back(c);
  }
  std::vector<ConstraintInfo> c_;
};

// phi over ConstraintsOnly: (lane fwd reward, lane fwd penalty, lane back reward, lane back penalty,
// yard, dock).
std::vector<int> phi6(int fr, int fp, int br, int bp, int yard, int dock) { return {fr, fp, br, bp, yard, dock}; }

// w* over ConstraintsOnly: roads rewarded 0.5 s per edge, the lane's wrong way worth 40 s per
// violation, the yard 90 s, the dock 20 s.
planner::Weights importances() {
  planner::Weights w(6);
  w << -0.5, 40.0, -0.5, 40.0, 90.0, 20.0;
  return w;
}

// The least cost of a user over every enumerated path of a task.
double true_optimum(const User& u, const EnumeratedProblem& p, int task) {
  double best = std::numeric_limits<double>::infinity();
  for (const PathInfo& q : p.all_paths(task)) best = std::min(best, *u.cost(q, p));
  return best;
}

}  // namespace

// ---- the battery: every registered simulated user model -------------------------------------------

TEST_CASE("user battery: every registered model is made by name, simulated, and describes itself as that kind") {
  EnumeratedProblem problem(3, 3, 1, 1, {{0, 8}});
  const std::vector<std::string> names = simulated_user_names();
  REQUIRE(names.size() >= 2);
  CHECK(names.front() == StudyOptions().user);  // the study's default is registered, first
  for (const std::string& name : names) {
    INFO("user " << name);
    CHECK(is_simulated_user(name));
    const planner::Weights w = hidden_weight(problem, 5);
    const auto u = make_simulated_user(name, w, SimulatedUserParams{}, 3);
    REQUIRE(u);
    CHECK(u->simulated());
    CHECK(u->describe()["kind"] == name);
    // the hidden weights are the w* it was given
    REQUIRE(u->hidden_weights());
    CHECK(*u->hidden_weights() == w);
  }
  CHECK_FALSE(is_simulated_user("terminal"));
  CHECK_THROWS_WITH(make_simulated_user("oracle", planner::Weights::Zero(problem.dim()), {}, 1),
                    Catch::Contains("'oracle'") && Catch::Contains("sim, noisy, rule") &&
                        Catch::Contains("lexicographic-noisy"));
  for (const char* name : {"sim", "noisy", "rule", "rule-noisy", "threshold", "threshold-noisy", "lexicographic",
                           "lexicographic-noisy"})
    CHECK(is_simulated_user(name));
}

TEST_CASE("user battery: every model has its own cost: time plus road rewards on a path that breaks no rule") {
  EnumeratedProblem problem(3, 3, 1, 1, {{0, 8}});
  const planner::Weights w = hidden_weight(problem, 5);
  std::vector<int> phi(static_cast<std::size_t>(problem.dim()), 0);
  phi[0] = 3;  // three edges along the road (a reward constraint)
  const PathInfo p = path(12.0, phi, 1);
  for (const std::string& name : simulated_user_names()) {
    INFO("user " << name);
    const auto u = make_simulated_user(name, w, {}, 3);
    REQUIRE(u->cost(p, problem));
    CHECK(*u->cost(p, problem) == Approx(12.0 + 3 * w[0]));
    // the drawn weights of its model have one entry per constraint
    CHECK(draw_simulated_user_weights(name, problem.constraints(), 1.0, 9).size() == problem.dim());
  }
  std::istringstream in;
  std::ostringstream out;
  CHECK_FALSE(TerminalUser(in, out).cost(p, problem));
}

TEST_CASE("user battery: every model prefers the path of much lower hidden cost, either way round") {
  EnumeratedProblem problem(3, 3, 1, 1, {{0, 8}});
  const planner::Weights w = planner::Weights::Constant(problem.dim(), 0.5);
  const std::vector<int> none(static_cast<std::size_t>(problem.dim()), 0);
  // ten edges in every constraint: a major violation of every rule for every model
  const std::vector<int> all(static_cast<std::size_t>(problem.dim()), 10);
  // equal times, the weights make the difference; and equal weights, the times do
  const PathInfo cheap_by_rules = path(10.0, none, 1), dear_by_rules = path(10.0 - 5.0, all, 2);
  const PathInfo cheap = path(10.0, none, 3), dear = path(2000.0, all, 4);
  for (const std::string& name : simulated_user_names()) {
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
      INFO("user " << name << ", seed " << seed);
      const auto u = make_simulated_user(name, w, SimulatedUserParams{}, seed);
      CHECK(u->choose(make_query(dear, cheap), problem) == Choice::kAlternative);
      CHECK(u->choose(make_query(cheap, dear), problem) == Choice::kBest);
      // far apart only through w* (a penalty of 1e3 s per edge)
      const auto strict = make_simulated_user(name, planner::Weights::Constant(problem.dim(), 1e3), {}, seed);
      CHECK(strict->choose(make_query(dear_by_rules, cheap_by_rules), problem) == Choice::kAlternative);
      CHECK(strict->choose(make_query(cheap_by_rules, dear_by_rules), problem) == Choice::kBest);
    }
  }
}

TEST_CASE("user battery: the same seed gives the same answers, and describe() rebuilds a user who answers alike") {
  EnumeratedProblem problem(3, 3, 1, 1, {{0, 8}});
  const planner::Weights w = planner::Weights::Constant(problem.dim(), 0.25);
  std::vector<int> one(static_cast<std::size_t>(problem.dim()), 0);
  one[0] = 1;
  // queries close to indifference, where a noisy user's draws decide
  std::vector<Query> queries;
  for (int i = 0; i < 40; ++i) {
    queries.push_back(make_query(path(10.0 + 0.05 * (i % 7), one, 2 * i), path(10.0 + 0.05 * (i % 5), std::vector<int>(one.size(), 0), 2 * i + 1)));
  }
  for (const std::string& name : simulated_user_names()) {
    INFO("user " << name);
    const SimulatedUserParams params{0.7};
    const auto a = make_simulated_user(name, w, params, 17);
    const auto b = make_simulated_user(name, w, params, 17);
    const auto again = user_from_json(a->describe(), problem.dim());
    CHECK(again->describe() == a->describe());
    REQUIRE(again->hidden_weights());
    CHECK(*again->hidden_weights() == w);
    for (const Query& q : queries) {
      const Choice c = a->choose(q, problem);
      CHECK(b->choose(q, problem) == c);
      CHECK(again->choose(q, problem) == c);
    }
    // a record of another dimension does not fit
    CHECK_THROWS_WITH(user_from_json(a->describe(), problem.dim() + 1), Catch::Contains("weights"));
  }
}

TEST_CASE("user battery: the deterministic models choose the path of lower own cost, the noisy ones mostly") {
  EnumeratedProblem problem(3, 4, 2, 2, {{0, 11}, {2, 9}});
  for (const std::string& name : simulated_user_names()) {
    INFO("user " << name);
    SimulatedUserParams params;
    params.beta = 5.0;
    const auto u = make_simulated_user(name, hidden_weight(problem, 3), params, 5);
    const bool noisy = name == "noisy" || name.find("-noisy") != std::string::npos;
    int agree = 0, asked = 0;
    for (int t = 0; t < problem.num_tasks(); ++t) {
      const std::vector<PathInfo>& paths = problem.all_paths(t);
      for (std::size_t i = 0; i + 1 < paths.size(); ++i) {
        const PathInfo& a = paths[i];
        const PathInfo& b = paths[i + 1];
        const double ca = *u->cost(a, problem), cb = *u->cost(b, problem);
        if (std::abs(ca - cb) < 1.0) continue;  // clear preferences only (beta 5/s: p >= 0.993)
        const Choice c = u->choose(make_query(a, b), problem);
        agree += (c == Choice::kAlternative) == (cb < ca);
        ++asked;
      }
    }
    REQUIRE(asked > 20);
    if (noisy) CHECK(agree >= asked * 9 / 10);
    else CHECK(agree == asked);
  }
}

TEST_CASE("user battery: the reference is the exact optimum for the linear users, an upper bound for the others") {
  for (const std::uint64_t seed : {1u, 2u, 3u}) {
    EnumeratedProblem problem(4, 3, seed, 3, {{0, 11}, {11, 0}, {3, 8}, {8, 3}});
    for (const std::string& name : simulated_user_names()) {
      INFO("user " << name << ", problem " << seed);
      // importances far above a path's time, so that breaking rules is a real trade-off
      planner::Weights w = draw_simulated_user_weights(name, problem.constraints(), 1.0, seed);
      if (name != "sim" && name != "noisy") w *= 0.05;
      const auto u = make_simulated_user(name, w, {}, seed);
      bool exact = false;
      const std::vector<PathInfo> best = user_best_paths(*u, problem, 2, &exact);
      REQUIRE(static_cast<int>(best.size()) == problem.num_tasks());
      CHECK(exact == (name == "sim" || name == "noisy"));
      for (int t = 0; t < problem.num_tasks(); ++t) {
        const double c = *u->cost(best[static_cast<std::size_t>(t)], problem);
        const double optimum = true_optimum(*u, problem, t);
        // never better than the true optimum, never worse than the candidates it holds
        CHECK(c >= optimum - 1e-9);
        CHECK(c <= *u->cost(problem.optimal_path(t, planner::Weights::Zero(problem.dim())), problem) + 1e-9);
        CHECK(c <= *u->cost(problem.optimal_path(t, problem.initial_weights()), problem) + 1e-9);
        if (exact) CHECK(c == Approx(optimum).epsilon(1e-12));
        // on these small grids the candidates hold the optimum of the rule and lexicographic users too
        // (a threshold user's optimum may clip a zone by a few edges, which no weight need produce)
        if (name.rfind("threshold", 0) != 0) CHECK(c == Approx(optimum).epsilon(1e-12));
      }
      // the same for any number of threads; no excess against itself
      bool exact1 = !exact;
      const std::vector<PathInfo> again = user_best_paths(*u, problem, 1, &exact1);
      CHECK(exact1 == exact);
      for (std::size_t t = 0; t < best.size(); ++t) CHECK(same_path(again[t], best[t]));
      CHECK(user_cost_excess(*u, problem, best, best) == 0.0);
    }
  }
}

TEST_CASE("users: the hidden-cost excess is the mean over tasks of C(P) / C(P*) - 1 under the user's cost") {
  const ConstraintsOnly problem;
  RuleUser u(importances(), false, 1.0, 0);
  // task 1: 100 s against a 50 s best; task 2: 30 s + the yard (90 s) against 60 s
  const std::vector<PathInfo> best = {path(50.0, phi6(0, 0, 0, 0, 0, 0), 1), path(60.0, phi6(0, 0, 0, 0, 0, 0), 2)};
  const std::vector<PathInfo> paths = {path(100.0, phi6(0, 0, 0, 0, 0, 0), 3), path(30.0, phi6(0, 0, 0, 0, 5, 0), 4)};
  CHECK(user_cost_excess(u, problem, paths, best) == Approx(0.5 * (1.0 + (120.0 / 60.0 - 1.0))));
  CHECK(user_cost_excess(u, problem, {}, {}) == 0.0);
}

TEST_CASE("users: hidden weights outside the learner's bounds are counted, not clamped") {
  const ConstraintsOnly problem;
  planner::Weights w = importances();
  w[0] = -1.5;  // a road worth more per edge than l = -0.99 allows
  w[4] = 2e5;   // a zone that matters more than u
  const OutsideBounds out = outside_bounds(w, problem);
  CHECK(out.below_lower == 1);
  CHECK(out.above_upper == 1);
  CHECK(out.total() == 2);
  RuleUser u(w, false, 1.0, 0);
  CHECK(*u.hidden_weights() == w);
  // its cost stays defined: the road edges are worth more than their time
  CHECK(*u.cost(path(10.0, phi6(8, 0, 0, 0, 0, 0), 1), problem) == Approx(10.0 - 8 * 1.5));
}

// ---- the models, one by one -------------------------------------------------------------------------

TEST_CASE("users: the rule user pays a broken rule once per path, however many edges break it") {
  const ConstraintsOnly problem;
  RuleUser u(importances(), false, 1.0, 0);
  const PathInfo ten = path(30.0, phi6(0, 0, 0, 0, 10, 0), 1), one = path(30.0, phi6(0, 0, 0, 0, 1, 0), 2);
  CHECK(*u.cost(ten, problem) == Approx(30.0 + 90.0));
  CHECK(*u.cost(one, problem) == *u.cost(ten, problem));
  // both lanes of the two-way road broken: one rule, paid once; rewards per edge
  CHECK(*u.cost(path(30.0, phi6(4, 2, 0, 3, 0, 0), 3), problem) == Approx(30.0 - 4 * 0.5 + 40.0));
  // several rules: each once
  CHECK(*u.cost(path(30.0, phi6(0, 1, 0, 0, 7, 2), 4), problem) == Approx(30.0 + 40.0 + 90.0 + 20.0));
  // so it trades a rule against time: breaking the dock (20 s) for 25 s saved, not for 15 s
  const PathInfo slow = path(60.0, phi6(0, 0, 0, 0, 0, 0), 5);
  CHECK(u.choose(make_query(slow, path(35.0, phi6(0, 0, 0, 0, 0, 9), 6)), problem) == Choice::kAlternative);
  CHECK(u.choose(make_query(slow, path(45.0, phi6(0, 0, 0, 0, 0, 9), 7)), problem) == Choice::kBest);
  // on a tie it keeps the current path
  CHECK(u.choose(make_query(slow, path(40.0, phi6(0, 0, 0, 0, 0, 1), 8)), problem) == Choice::kBest);
}

TEST_CASE("users: the threshold user ignores a minor violation and is decided by a major one") {
  const ConstraintsOnly problem;
  ThresholdUser u(importances(), 3, false, 1.0, 0);
  CHECK(u.minor_edges() == 3);
  const PathInfo clean = path(60.0, phi6(0, 0, 0, 0, 0, 0), 1);
  // three edges in the yard are minor: free; four are major: the yard's 90 s
  CHECK(*u.cost(path(50.0, phi6(0, 0, 0, 0, 3, 0), 2), problem) == Approx(50.0));
  CHECK(*u.cost(path(50.0, phi6(0, 0, 0, 0, 4, 0), 3), problem) == Approx(140.0));
  CHECK(u.choose(make_query(clean, path(50.0, phi6(0, 0, 0, 0, 3, 0), 2)), problem) == Choice::kAlternative);
  CHECK(u.choose(make_query(clean, path(50.0, phi6(0, 0, 0, 0, 4, 0), 3)), problem) == Choice::kBest);
  // the paper's section 6.2: the minor violation alone is accepted, with a major one the path is not
  const PathInfo minor_only = path(40.0, phi6(0, 0, 0, 0, 0, 2), 4);
  const PathInfo minor_and_major = path(30.0, phi6(0, 0, 0, 0, 12, 2), 5);
  CHECK(u.choose(make_query(clean, minor_only), problem) == Choice::kAlternative);
  CHECK(u.choose(make_query(clean, minor_and_major), problem) == Choice::kBest);
  // the edges of a rule's penalty constraints add up: 2 + 2 wrong-way edges on the lane are major
  CHECK(*u.cost(path(50.0, phi6(0, 2, 0, 2, 0, 0), 6), problem) == Approx(90.0));
  CHECK(*u.cost(path(50.0, phi6(0, 2, 0, 1, 0, 0), 7), problem) == Approx(50.0));
  CHECK_THROWS_WITH(ThresholdUser(importances(), -1, false, 1.0, 0), Catch::Contains("minor_edges"));
}

TEST_CASE("users: the lexicographic user never prefers a path breaking a protected rule when the other keeps it") {
  const ConstraintsOnly problem;
  // protected from 60 s: the yard (90 s) is, the lane (40 s) and the dock (20 s) are not
  LexicographicUser u(importances(), 60.0, 3600.0, false, 1.0, 0);
  CHECK(u.is_protected(90.0));
  CHECK_FALSE(u.is_protected(40.0));
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> time(10.0, 1000.0);
  std::uniform_int_distribution<int> edges(0, 6);
  for (int i = 0; i < 500; ++i) {
    // one path through the yard, one not, any times and other violations
    const PathInfo through = path(time(rng), phi6(edges(rng), edges(rng), edges(rng), edges(rng), 1 + edges(rng), edges(rng)), 1);
    const PathInfo around = path(time(rng), phi6(edges(rng), edges(rng), edges(rng), edges(rng), 0, edges(rng)), 2);
    INFO("through " << through.time_s << " s, around " << around.time_s << " s");
    CHECK(u.choose(make_query(around, through), problem) == Choice::kBest);
    CHECK(u.choose(make_query(through, around), problem) == Choice::kAlternative);
  }
  // the unprotected rules are traded against time as the rule user trades them
  const PathInfo slow = path(60.0, phi6(0, 0, 0, 0, 0, 0), 3);
  CHECK(u.choose(make_query(slow, path(35.0, phi6(0, 0, 0, 0, 0, 9), 4)), problem) == Choice::kAlternative);
  CHECK(u.choose(make_query(slow, path(45.0, phi6(0, 0, 0, 0, 0, 9), 5)), problem) == Choice::kBest);
  CHECK(*u.cost(path(30.0, phi6(0, 0, 0, 0, 2, 1), 6), problem) == Approx(30.0 + 3600.0 + 20.0));
  CHECK_THROWS_WITH(LexicographicUser(importances(), 0.0, 3600.0, false, 1.0, 0), Catch::Contains("protect_above_s"));
  CHECK_THROWS_WITH(LexicographicUser(importances(), 60.0, -1.0, false, 1.0, 0), Catch::Contains("protected_cost_s"));
}

TEST_CASE("users: the noisy rule-level users choose with probability sigma(beta (C_best - C_alt)) of their own cost") {
  const ConstraintsOnly problem;
  RuleUser u(importances(), true, 0.1, 99);
  CHECK(u.noisy());
  // the alternative saves 30 s and breaks the dock (20 s): 10 s cheaper
  const Query q = make_query(path(60.0, phi6(0, 0, 0, 0, 0, 0), 1), path(30.0, phi6(0, 0, 0, 0, 0, 4), 2));
  const double p = 1.0 / (1.0 + std::exp(-0.1 * 10.0));
  CHECK(u.p_alternative(q, problem) == Approx(p));
  const int n = 20000;
  int alt = 0;
  for (int i = 0; i < n; ++i) alt += u.choose(q, problem) == Choice::kAlternative;
  CHECK(std::abs(alt / double(n) - p) < 4.0 * std::sqrt(p * (1 - p) / n));
  CHECK(u.describe()["kind"] == "rule-noisy");
  CHECK(u.describe()["beta"] == 0.1);
  CHECK_THROWS_WITH(RuleUser(importances(), true, 0.0, 1), Catch::Contains("beta"));
  // a deterministic one records no beta or seed
  CHECK_FALSE(RuleUser(importances(), false, 0.0, 1).describe().contains("beta"));
}

TEST_CASE("users: the linear user keeps the current path on a tie") {
  EnumeratedProblem problem(3, 3, 1, 1, {{0, 8}});
  LinearUser user(Eigen::VectorXd::Constant(problem.dim(), 1.0));
  std::vector<int> one(static_cast<std::size_t>(problem.dim()), 0);
  one[0] = 1;
  // 9 s + 1 s of weight against 10 s: equal cost
  CHECK(user.choose(make_query(path(10.0, std::vector<int>(one.size(), 0), 1), path(9.0, one, 2)), problem) == Choice::kBest);
  CHECK(user.choose(make_query(path(10.0, std::vector<int>(one.size(), 0), 1), path(8.9, one, 2)), problem) ==
        Choice::kAlternative);
}

TEST_CASE("users: the Boltzmann user chooses with probability sigma(beta (C_best - C_alt))") {
  EnumeratedProblem problem(3, 3, 1, 1, {{0, 8}});
  const std::vector<int> zero(static_cast<std::size_t>(problem.dim()), 0);
  BoltzmannUser user(Eigen::VectorXd::Zero(problem.dim()), 0.5, 2024);
  const Query q = make_query(path(11.0, zero, 1), path(10.0, zero, 2));  // alternative 1 s cheaper
  const double p = 1.0 / (1.0 + std::exp(-0.5));
  CHECK(user.p_alternative(q) == Approx(p));
  const int n = 20000;
  int alt = 0;
  for (int i = 0; i < n; ++i) alt += user.choose(q, problem) == Choice::kAlternative;
  // within four standard errors
  CHECK(std::abs(alt / double(n) - p) < 4.0 * std::sqrt(p * (1 - p) / n));
  // the same seed gives the same answers
  BoltzmannUser a(Eigen::VectorXd::Zero(problem.dim()), 0.5, 7), b(Eigen::VectorXd::Zero(problem.dim()), 0.5, 7);
  for (int i = 0; i < 100; ++i) CHECK(a.choose(q, problem) == b.choose(q, problem));
  CHECK_THROWS_AS(BoltzmannUser(Eigen::VectorXd::Zero(1), 0.0, 1), aplnav::InputError);
}

TEST_CASE("users: the terminal user sees durations and violated rules and types 1 or 2") {
  EnumeratedProblem problem(3, 3, 1, 1, {{0, 8}});
  std::vector<int> phi(static_cast<std::size_t>(problem.dim()), 0);
  phi[static_cast<std::size_t>(problem.dim() - 1)] = 2;  // the avoid zone, a penalty
  const Query q = make_query(path(12.5, std::vector<int>(phi.size(), 0), 1), path(9.0, phi, 2));
  std::istringstream in("maybe\n2\n");
  std::ostringstream out;
  TerminalUser user(in, out);
  CHECK_FALSE(user.simulated());
  CHECK(user.choose(q, problem) == Choice::kAlternative);
  CHECK_THAT(out.str(), Catch::Contains("12.5 s") && Catch::Contains("9.0 s") && Catch::Contains("violates: zone0") &&
                            Catch::Contains("Please type 1 or 2"));
  std::istringstream one("1\n");
  TerminalUser first(one, out);
  CHECK(first.choose(q, problem) == Choice::kBest);
  std::istringstream empty("");
  TerminalUser none(empty, out);
  CHECK_THROWS_WITH(none.choose(q, problem), Catch::Contains("input ended"));
}

TEST_CASE("users: a user record that does not fit is an input error") {
  CHECK_THROWS_WITH(user_from_json({{"kind", "sim"}, {"w_star", {1.0}}}, 2), Catch::Contains("2 weights"));
  CHECK_THROWS_WITH(user_from_json({{"kind", "terminal"}}, 2),
                    Catch::Contains("not a simulated user (sim, noisy, rule"));
  CHECK_THROWS_WITH(user_from_json({{"w_star", {1.0}}}, 1), Catch::Contains("lexicographic-noisy or terminal"));
  CHECK_THROWS_WITH(user_from_json({{"kind", "noisy"}, {"w_star", {1.0}}}, 1), Catch::Contains("beta"));
  CHECK_THROWS_WITH(user_from_json({{"kind", "rule-noisy"}, {"w_star", {1.0}}}, 1), Catch::Contains("beta"));
  CHECK_THROWS_WITH(user_from_json({{"kind", "threshold"}, {"w_star", {1.0}}}, 1), Catch::Contains("minor_edges"));
  CHECK_THROWS_WITH(user_from_json({{"kind", "lexicographic"}, {"w_star", {1.0}}, {"protect_above_s", 60.0}}, 1),
                    Catch::Contains("protected_cost_s"));
  // a record's parameters rebuild the user they describe
  const auto t = user_from_json({{"kind", "threshold"}, {"w_star", {1.0}}, {"minor_edges", 7}}, 1);
  CHECK(dynamic_cast<const ThresholdUser&>(*t).minor_edges() == 7);
}
