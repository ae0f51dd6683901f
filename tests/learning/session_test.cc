// Tests of learning sessions (learning/session.h), run over every policy.
#include "learning/session.h"

#include <catch2/catch.hpp>

#include "learning/users.h"
#include "tests/learning/enumerated_problem.h"

using namespace aplnav::learning;
using aplnav::learning::testing::EnumeratedProblem;
using aplnav::learning::testing::hidden_weight;

namespace {

const std::vector<std::string> kAll = policy_names();

// The bayes learner (small sample sets keep the tests fast).
LearnerOptions bayes(double beta = 1.0, int samples = 60) {
  LearnerOptions l;
  l.model = LearnerModel::kBayes;
  l.posterior.beta = beta;
  l.posterior.samples = samples;
  return l;
}

// Options of a session with `policy`; the policies that need a posterior get the bayes learner.
SessionOptions options_for(const std::string& policy, std::uint64_t seed, int iterations, int sample) {
  SessionOptions o;
  o.policy.name = policy;
  o.policy.i_max = policy == "random" ? 400 : 0;
  o.iterations = iterations;
  o.sample = sample;
  o.seed = seed;
  if (policy_needs_posterior(policy)) o.learner = bayes();
  return o;
}

// Runs a session to its end with `user`.
void run(Session& session, User& user, const Problem& problem) {
  while (!session.done()) {
    const auto q = session.next_query();
    if (!q) break;
    session.answer(user.choose(*q, problem));
  }
}

}  // namespace

TEST_CASE("session: the initial best paths are optimal for w^0, penalties at u and rewards at l") {
  EnumeratedProblem problem(4, 3, 1, 2, {{0, 11}, {11, 0}, {3, 8}});
  Session session(problem, options_for("minvertex", 1, 20, 0));
  const Eigen::VectorXd w0 = session.initial_weights();
  for (int k = 0; k < problem.dim(); ++k) {
    const ConstraintInfo& c = problem.constraints()[static_cast<std::size_t>(k)];
    CHECK(w0[k] == (c.penalty ? c.upper : c.lower));
  }
  for (int t = 0; t < problem.num_tasks(); ++t) {
    CHECK(same_path(session.tasks()[static_cast<std::size_t>(t)].best, problem.optimal_path(t, w0)));
    CHECK(session.tasks()[static_cast<std::size_t>(t)].shown.size() == 1);
  }
}

TEST_CASE("session: for the deterministic user w* stays in F and no best path gets costlier under w*") {
  for (const std::string& kind : kAll) {
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      EnumeratedProblem problem(4, 3, seed, 3, {{0, 11}, {11, 0}, {3, 8}, {8, 3}, {1, 10}});
      const Eigen::VectorXd w_star = hidden_weight(problem, seed * 31);
      LinearUser user(w_star);
      Session session(problem, options_for(kind, seed, 30, seed % 2 ? 2 : 0));
      INFO("policy " << kind << ", seed " << seed);
      std::vector<double> cost;
      for (const TaskState& t : session.tasks()) cost.push_back(path_cost(t.best, w_star));
      while (!session.done()) {
        const auto q = session.next_query();
        if (!q) break;
        const AnswerOutcome out = session.answer(user.choose(*q, problem));
        CHECK_FALSE(out.inconsistent);
        CHECK(session.space().contains(w_star));
        for (std::size_t t = 0; t < cost.size(); ++t) {
          const double now = path_cost(session.tasks()[t].best, w_star);
          CHECK(now <= cost[t] + 1e-9);
          cost[t] = now;
        }
      }
      CHECK(session.inconsistent() == 0);
    }
  }
}

TEST_CASE("session: a single-task session run to convergence ends on a path optimal under w*") {
  for (const std::string& kind : kAll) {
    for (std::uint64_t seed = 1; seed <= 6; ++seed) {
      for (const auto& task : std::vector<std::pair<int, int>>{{0, 14}, {10, 4}}) {
        EnumeratedProblem problem(5, 3, seed, 3 + seed % 2, {task});
        const Eigen::VectorXd w_star = hidden_weight(problem, seed * 7 + 1);
        LinearUser user(w_star);
        Session session(problem, options_for(kind, seed, 200, 0));
        while (!session.done()) {
          const auto q = session.next_query();
          if (!q) break;
          session.answer(user.choose(*q, problem));
        }
        INFO("policy " << kind << ", seed " << seed << ", iterations " << session.iteration());
        REQUIRE(session.converged());
        // the enumerated optimum under w*
        double best = 1e300;
        for (const PathInfo& p : problem.all_paths(0)) best = std::min(best, path_cost(p, w_star));
        CHECK(path_cost(session.tasks()[0].best, w_star) == Approx(best).epsilon(1e-9));
      }
    }
  }
}

TEST_CASE("session: the budget stops a session and w_final is argmax 1.w over F") {
  EnumeratedProblem problem(4, 3, 2, 3, {{0, 11}, {11, 0}, {3, 8}, {8, 3}});
  LinearUser user(hidden_weight(problem, 5));
  Session session(problem, options_for("minvertex", 2, 3, 0));
  while (!session.done()) {
    const auto q = session.next_query();
    if (!q) break;
    session.answer(user.choose(*q, problem));
  }
  CHECK(session.iteration() <= 3);
  const Eigen::VectorXd w = session.final_weights();
  FeasibleSpace f = session.space();
  CHECK(f.contains(w));
  // no vertex of F has a larger sum
  for (const auto& v : aplnav::learning::testing::brute_force_vertices(f)) CHECK(v.sum() <= w.sum() + 1e-6);
}

TEST_CASE("session: passive learning changes another task's alternatives but not its best path") {
  EnumeratedProblem problem(4, 3, 3, 3, {{0, 11}, {11, 0}});
  LinearUser user(hidden_weight(problem, 9));
  Session session(problem, options_for("minvertex", 3, 1, 0));
  const PathInfo before0 = session.tasks()[0].best;
  const PathInfo before1 = session.tasks()[1].best;
  const auto q = session.next_query();
  REQUIRE(q);
  session.answer(Choice::kAlternative);
  const int other = 1 - q->task;
  CHECK(same_path(session.tasks()[static_cast<std::size_t>(other)].best, other == 0 ? before0 : before1));
  CHECK(session.tasks()[static_cast<std::size_t>(other)].times_asked == 0);
  CHECK(same_path(session.tasks()[static_cast<std::size_t>(q->task)].best, q->alternative));
  CHECK(session.alpha_all() == 1.0);
  CHECK(session.alpha_tasks() == 1.0);
}

TEST_CASE("session: an answer that would empty F is flagged, set aside, and learning goes on") {
  int total_inconsistent = 0, pinned = 0;
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    EnumeratedProblem problem(4, 3, seed, 3, {{0, 11}, {11, 0}, {3, 8}, {8, 3}, {1, 10}, {10, 1}});
    // a very noisy user answers almost at random
    BoltzmannUser user(hidden_weight(problem, seed), 0.01, seed);
    Session session(problem, options_for("minvertex", seed, 20, 2));
    while (!session.done()) {
      const auto q = session.next_query();
      if (!q) break;
      const int rows = session.space().num_rows();
      const std::size_t shown = session.tasks()[static_cast<std::size_t>(q->task)].shown.size();
      const Choice c = user.choose(*q, problem);
      const AnswerOutcome out = session.answer(c);
      // the alternative has been shown either way; F grows only by consistent answers
      CHECK(session.tasks()[static_cast<std::size_t>(q->task)].shown.size() == shown + 1);
      CHECK(session.space().num_rows() == rows + (out.inconsistent ? 0 : 1));
      if (out.inconsistent) {
        ++total_inconsistent;
        FeasibleSpace f = session.space();
        // it would empty F, or pin F to a hyperplane (no weight holds it and the kept rows strictly)
        CHECK_FALSE(f.admits_strictly(out.halfspace));
        pinned += f.admits(out.halfspace);
        CHECK(session.set_aside().back().b == out.halfspace.b);
        // the chosen path is the best one now
        CHECK(same_path(session.tasks()[static_cast<std::size_t>(q->task)].best,
                        c == Choice::kAlternative ? q->alternative : q->best));
      }
    }
    CHECK(session.inconsistent() == static_cast<int>(session.set_aside().size()));
  }
  // the noisy user did contradict itself somewhere, so the checks above ran
  CHECK(total_inconsistent > 0);
  WARN(total_inconsistent << " answers set aside, " << pinned << " of them only because they pin F to a hyperplane");
}

TEST_CASE("session: without constraints there is nothing to learn") {
  EnumeratedProblem problem(3, 3, 1, 0, {{0, 8}});
  // 3 x 3 grid: the middle row road still gives two constraints, so use a problem view without them
  struct NoConstraints : Problem {
    const EnumeratedProblem& inner;
    std::vector<ConstraintInfo> none;
    explicit NoConstraints(const EnumeratedProblem& p) : inner(p) {}
    int num_tasks() const override { return inner.num_tasks(); }
    std::string task_name(int t) const override { return inner.task_name(t); }
    const std::vector<ConstraintInfo>& constraints() const override { return none; }
    PathInfo optimal_path(int t, const Eigen::VectorXd&) const override {
      PathInfo p = inner.optimal_path(t, Eigen::VectorXd::Zero(inner.dim()));
      p.phi.clear();
      return p;
    }
    SpecMetrics metrics(const Eigen::VectorXd&) const override { return {1, 1, 1}; }
  } view(problem);
  Session session(view, options_for("minvertex", 1, 20, 0));
  CHECK(session.converged());
  CHECK(session.done());
  CHECK(session.final_weights().size() == 0);
}

// ---- learner models ---------------------------------------------------------------------------------

TEST_CASE("session: options that do not fit together are input errors that say what to change") {
  EnumeratedProblem problem(4, 3, 1, 2, {{0, 11}});
  for (const std::string& name : kAll) {
    if (!policy_needs_posterior(name)) continue;
    SessionOptions o = options_for(name, 1, 5, 0);
    o.learner = LearnerOptions();
    CHECK_THROWS_WITH(Session(problem, o), Catch::Contains(name) && Catch::Contains("--learner bayes"));
  }
  SessionOptions o = options_for("minvertex", 1, 5, 0);
  o.task_choice = make_task_choice("maxscore");
  CHECK_THROWS_WITH(Session(problem, o), Catch::Contains("maxscore") && Catch::Contains("minvertex"));
  o = options_for("minvertex", 1, 5, 0);
  o.learner = bayes(-1.0);
  CHECK_THROWS_WITH(Session(problem, o), Catch::Contains("beta"));
  // the scoring policies choose between tasks by their score unless told otherwise
  CHECK(effective_task_choice(options_for("minvertex", 1, 5, 0)) == nullptr);
  REQUIRE(effective_task_choice(options_for("volume", 1, 5, 0)));
  CHECK(effective_task_choice(options_for("volume", 1, 5, 0))->name() == "maxscore");
}

TEST_CASE("session: with bayes the vertex policies ask the same queries and keep the same F as with feasible") {
  for (const std::string& name : kAll) {
    if (policy_needs_posterior(name)) continue;
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      INFO("policy " << name << ", seed " << seed);
      EnumeratedProblem problem(4, 3, seed, 3, {{0, 11}, {11, 0}, {3, 8}, {8, 3}});
      SessionOptions hard = options_for(name, seed, 12, 2), soft = hard;
      soft.learner = bayes();
      Session a(problem, hard), b(problem, soft);
      BoltzmannUser ua(hidden_weight(problem, seed), 0.2, seed), ub(hidden_weight(problem, seed), 0.2, seed);
      while (!a.done()) {
        const auto qa = a.next_query();
        const auto qb = b.next_query();
        REQUIRE(qa.has_value() == qb.has_value());
        if (!qa) break;
        CHECK(qa->task == qb->task);
        CHECK(same_path(qa->alternative, qb->alternative));
        CHECK_FALSE(qa->prediction);
        REQUIRE(qb->prediction);
        const AnswerOutcome oa = a.answer(ua.choose(*qa, problem));
        const AnswerOutcome ob = b.answer(ub.choose(*qb, problem));
        CHECK(oa.inconsistent == ob.inconsistent);
        CHECK_FALSE(oa.posterior);
        CHECK(ob.posterior);
      }
      CHECK(b.done());
      CHECK(a.space().num_rows() == b.space().num_rows());
      CHECK(a.accepted() == b.accepted());
      CHECK(a.posterior() == nullptr);
      REQUIRE(b.posterior() != nullptr);
      CHECK(static_cast<int>(b.posterior()->answers().size()) == b.iteration());
    }
  }
}

TEST_CASE("session: with bayes a noisy answer never empties anything, and both final rules give weights in the bounds") {
  for (const FinalRule rule : {FinalRule::kArgmax, FinalRule::kMean}) {
    int inconsistent = 0;
    for (std::uint64_t seed = 1; seed <= 8; ++seed) {
      EnumeratedProblem problem(4, 3, seed, 3, {{0, 11}, {11, 0}, {3, 8}, {8, 3}, {1, 10}, {10, 1}});
      // a very noisy user contradicts itself
      BoltzmannUser user(hidden_weight(problem, seed), 0.01, seed);
      SessionOptions o = options_for(seed % 2 ? "infogain" : "minvertex", seed, 20, 2);
      o.learner = bayes(1.0, 80);
      o.learner.final_rule = rule;
      Session session(problem, o);
      while (!session.done()) {
        const auto q = session.next_query();
        if (!q) break;
        const AnswerOutcome out = session.answer(user.choose(*q, problem));
        inconsistent += out.inconsistent;
        REQUIRE(out.posterior);
        CHECK(out.posterior->ess_min > 0.0);
        CHECK(session.posterior()->samples().allFinite());
        CHECK(session.posterior()->log_likelihoods().allFinite());
        // the specification the rule gives now lies in the bounds
        const Eigen::VectorXd w = session.current_weights();
        CHECK(FeasibleSpace(problem.lower(), problem.upper()).contains(w));
        const double size = session.remaining_size();
        CHECK(size >= 0.0);
        CHECK(size <= 1.5);
      }
      const BayesFinal fin = session.bayes_final();
      CHECK(fin.w == session.final_weights());
      if (rule == FinalRule::kArgmax) {
        // R holds the answers the best-explaining sample agrees with, and contains that sample
        CHECK(fin.answers_kept <= static_cast<int>(session.posterior()->answers().size()));
        FeasibleSpace region(problem.lower(), problem.upper());
        for (const HalfSpace& h : session.posterior()->answers()) {
          if (h.a.dot(session.posterior()->sample(fin.best_sample)) <= h.b) region.add(h);
        }
        CHECK(region.contains(fin.w));
        CHECK(region.contains(session.posterior()->sample(fin.best_sample)));
      } else {
        CHECK(fin.w == session.posterior()->mean());
      }
    }
    CHECK(inconsistent > 0);
  }
}

TEST_CASE("session: with consistent answers the bayes argmax rule gives the paper's w_final") {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    EnumeratedProblem problem(4, 3, seed, 3, {{0, 11}, {11, 0}, {3, 8}, {8, 3}});
    LinearUser ua(hidden_weight(problem, seed)), ub(hidden_weight(problem, seed));
    SessionOptions hard = options_for("minvertex", seed, 10, 0), soft = hard;
    soft.learner = bayes(5.0, 100);
    Session a(problem, hard), b(problem, soft);
    run(a, ua, problem);
    run(b, ub, problem);
    const BayesFinal fin = b.bayes_final();
    INFO("seed " << seed << ": the best sample agrees with " << fin.answers_kept << " of " << b.iteration() << " answers");
    if (fin.answers_kept == b.iteration()) CHECK(fin.w == a.final_weights());
  }
}

TEST_CASE("session: the bayes posterior concentrates on weights equivalent to w* for a linear user") {
  // equivalent: the same optimal path for every task (section 3.3.3)
  auto equivalent_share = [](const Problem& problem, const Posterior& post, const Eigen::VectorXd& w_star) {
    std::vector<PathInfo> star;
    for (int t = 0; t < problem.num_tasks(); ++t) star.push_back(problem.optimal_path(t, w_star));
    int same = 0;
    for (int i = 0; i < post.size(); ++i) {
      bool all = true;
      for (int t = 0; t < problem.num_tasks() && all; ++t) all = same_path(problem.optimal_path(t, post.sample(i)), star[static_cast<std::size_t>(t)]);
      same += all;
    }
    return static_cast<double>(same) / post.size();
  };
  for (const std::string& policy : std::vector<std::string>{"minvertex", "infogain", "volume"}) {
    double before = 0.0, after = 0.0;
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
      EnumeratedProblem problem(4, 3, seed, 3, {{0, 11}, {11, 0}, {3, 8}, {8, 3}, {1, 10}, {10, 1}});
      const Eigen::VectorXd w_star = hidden_weight(problem, seed * 13);
      LinearUser user(w_star);
      SessionOptions o = options_for(policy, seed, 40, 0);
      o.learner = bayes(3.0, 200);
      Session session(problem, o);
      const double spread0 = session.remaining_size();
      before += equivalent_share(problem, *session.posterior(), w_star) / 4;
      run(session, user, problem);
      after += equivalent_share(problem, *session.posterior(), w_star) / 4;
      INFO("policy " << policy << ", seed " << seed << ", " << session.iteration() << " answers");
      CHECK(session.remaining_size() < spread0);
    }
    INFO("policy " << policy << ": share of samples equivalent to w*, before " << before << ", after " << after);
    // measured: from 0.11 to 0.56 (minvertex), 0.60 (infogain), 0.58 (volume)
    CHECK(after > 0.4);
    CHECK(after > 3.0 * before);
  }
}

TEST_CASE("session: the width of F is 1 for the box and never grows") {
  EnumeratedProblem problem(4, 3, 2, 3, {{0, 11}, {11, 0}, {3, 8}});
  Session session(problem, options_for("minvertex", 2, 10, 0));
  CHECK(session.feasible_width() == Approx(1.0));
  CHECK(session.remaining_size() == session.feasible_width());
  CHECK(session.current_weights() == session.final_weights());
  LinearUser user(hidden_weight(problem, 3));
  double last = session.feasible_width();
  while (!session.done()) {
    const auto q = session.next_query();
    if (!q) break;
    session.answer(user.choose(*q, problem));
    const double now = session.feasible_width();
    CHECK(now <= last + 1e-9);
    CHECK(now >= 0.0);
    last = now;
  }
  CHECK(last < 1.0);
}
