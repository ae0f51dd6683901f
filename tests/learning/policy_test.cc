// Tests of the policies (learning/policy.h): one battery run over every registered policy (OMPL's
// StateSpaceTest), then the properties of each algorithm. The battery gives every policy the posterior
// of a bayes learner that saw the same answers (learning/posterior.h); the policies that need it
// (volume, infogain) propose posterior samples as well as vertices of F, so for them "a vertex of F"
// reads "a weight inside the bounds", and they are checked without a posterior too (an input error).
#include "learning/policy.h"

#include <catch2/catch.hpp>

#include "learning/name_list.h"
#include "learning/session.h"
#include "learning/users.h"
#include "tests/learning/enumerated_problem.h"
#include "worlds/errors.h"

using namespace aplnav::learning;
using aplnav::learning::testing::brute_force_vertices;
using aplnav::learning::testing::EnumeratedProblem;
using aplnav::learning::testing::hidden_weight;

namespace {

// Options under which a policy searches F completely (vertexsearch: no pop limit; random: many draws;
// volume, infogain: minVertex without a pop limit and every posterior sample).
PolicyOptions complete(const std::string& name, int k = 1) {
  PolicyOptions o;
  o.name = name;
  o.k = k;
  o.i_max = name == "random" ? 400 : 0;
  o.candidates = 1000;
  return o;
}

// True if some vertex of F has an optimal path for `task` that is not among `shown`.
bool has_new_vertex_path(const EnumeratedProblem& p, int task, const FeasibleSpace& f, const std::vector<PathInfo>& shown) {
  for (const Eigen::VectorXd& w : brute_force_vertices(f)) {
    const PathInfo path = p.optimal_path(task, w);
    if (std::none_of(shown.begin(), shown.end(), [&](const PathInfo& s) { return same_path(s, path); })) return true;
  }
  return false;
}

// The bayes learner with a small sample set, for the battery.
LearnerOptions small_bayes() {
  LearnerOptions l;
  l.model = LearnerModel::kBayes;
  l.posterior.samples = 40;
  return l;
}

// True if a vertex of F is what the policy must return (every policy but the posterior ones).
bool proposes_vertices(const std::string& name) { return !policy_needs_posterior(name); }

// True if w lies in the bounds of F (within its tolerance).
bool in_box(const FeasibleSpace& f, const Eigen::VectorXd& w) { return FeasibleSpace(f.lower(), f.upper()).contains(w); }

// A learner's state part way through a session: F with the rows of `answers` answers of a linear user,
// the tasks as the session has them, and the posterior of a bayes learner with those answers (minvertex
// asks the same queries with either learner).
struct Midway {
  EnumeratedProblem problem;
  FeasibleSpace space;
  std::vector<TaskState> tasks;
  Posterior posterior;
};

Midway midway(std::uint64_t seed, int answers) {
  EnumeratedProblem problem(4, 3, seed, 2, {{0, 11}, {3, 8}, {8, 1}});
  SessionOptions o;
  o.iterations = answers;
  o.sample = 0;
  o.seed = seed;
  o.learner = small_bayes();
  Session session(problem, o);
  LinearUser user(hidden_weight(problem, seed + 50));
  while (!session.done()) {
    const auto q = session.next_query();
    if (!q) break;
    session.answer(user.choose(*q, problem));
  }
  return Midway{problem, session.space(), session.tasks(), *session.posterior()};
}

TaskView view_of(const TaskState& t, const Posterior* posterior) {
  TaskView view;
  for (const PathInfo& s : t.shown) view.shown.push_back(&s);
  view.best = &t.best_weight;
  view.best_path = &t.best;
  view.posterior = posterior;
  return view;
}

}  // namespace

// ---- the battery: every registered policy --------------------------------------------------------

TEST_CASE("policy battery: every registered name makes its policy, and a wrong name lists the names") {
  const std::vector<std::string> names = policy_names();
  REQUIRE(names.size() >= 3);
  CHECK(names.front() == PolicyOptions().name);  // the default is registered, first
  for (const std::string& name : names) {
    PolicyOptions o;
    o.name = name;
    o.k = 3;
    o.i_max = 17;
    const auto policy = make_policy(o);
    REQUIRE(policy);
    CHECK(policy->name() == name);
    CHECK(policy->k() == 3);
    CHECK(policy->i_max() == 17);
    CHECK(checked_policy_name(name) == name);
  }
  PolicyOptions wrong;
  wrong.name = "greedy";
  CHECK_THROWS_AS(make_policy(wrong), aplnav::InputError);
  CHECK_THROWS_WITH(make_policy(wrong), Catch::Contains("'greedy'") && Catch::Contains(name_list(names)));
  CHECK_THROWS_WITH(checked_policy_name("MinVertex"), Catch::Contains(name_list(names)));
  for (const char* expected : {"minvertex", "vertexsearch", "random", "maxregret", "volume", "infogain"}) {
    CHECK(std::find(names.begin(), names.end(), expected) != names.end());
  }
}

TEST_CASE("policy battery: a policy that needs a posterior says so without one, the others run with or without") {
  Midway m = midway(2, 1);
  for (const std::string& name : policy_names()) {
    INFO("policy " << name);
    const auto policy = make_policy(complete(name));
    CHECK(policy->needs_posterior() == policy_needs_posterior(name));
    CHECK(policy->scores() == policy_scores(name));
    const TaskState& task = m.tasks[0];
    const PathFn path_of = [&](const Eigen::VectorXd& w) { return m.problem.optimal_path(0, w); };
    LpCache cache;
    if (policy->needs_posterior()) {
      CHECK_THROWS_WITH(policy->propose(m.space, cache, view_of(task, nullptr), path_of, 1),
                        Catch::Contains(name) && Catch::Contains("--learner bayes"));
    } else {
      const auto a = policy->propose(m.space, cache, view_of(task, nullptr), path_of, 1);
      const auto b = policy->propose(m.space, cache, view_of(task, &m.posterior), path_of, 1);
      REQUIRE(a.size() == b.size());
      for (std::size_t i = 0; i < a.size(); ++i) CHECK(a[i].vertex.w == b[i].vertex.w);
    }
  }
}

TEST_CASE("policy battery: proposals are at most k vertices of F with new, distinct, optimal paths, searches are counted") {
  for (const std::string& name : policy_names()) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      for (const int answers : {0, 2}) {
        Midway m = midway(seed, answers);
        const std::vector<Eigen::VectorXd> vertices = brute_force_vertices(m.space);
        for (const int k : {1, 2, 3}) {
          const auto policy = make_policy(complete(name, k));
          for (int t = 0; t < m.problem.num_tasks(); ++t) {
            INFO("policy " << name << ", seed " << seed << ", answers " << answers << ", k " << k << ", task " << t);
            const TaskState& task = m.tasks[static_cast<std::size_t>(t)];
            int calls = 0;
            const PathFn path_of = [&](const Eigen::VectorXd& w) {
              ++calls;
              return m.problem.optimal_path(t, w);
            };
            LpCache cache;
            PolicyStats stats;
            const auto found = policy->propose(m.space, cache, view_of(task, &m.posterior), path_of, seed, &stats);
            CHECK(static_cast<int>(found.size()) <= k);
            for (std::size_t i = 0; i < found.size(); ++i) {
              const Candidate& c = found[i];
              if (proposes_vertices(name)) {
                // a vertex of F
                CHECK(m.space.contains(c.vertex.w));
                CHECK(std::any_of(vertices.begin(), vertices.end(),
                                  [&](const Eigen::VectorXd& v) { return m.space.same_point(v, c.vertex.w); }));
              } else {
                // a weight inside the bounds, scored, the best score first; never the best path's twin
                CHECK(in_box(m.space, c.vertex.w));
                REQUIRE(c.score);
                if (i > 0) CHECK(*c.score <= *found[i - 1].score);
                CHECK_FALSE(same_features(c.path, task.best));
              }
              CHECK(c.score.has_value() == policy->scores());
              // its optimal path, new for the task and for the call
              CHECK(same_path(c.path, m.problem.optimal_path(t, c.vertex.w)));
              for (const PathInfo& s : task.shown) CHECK_FALSE(same_path(s, c.path));
              for (std::size_t j = 0; j < i; ++j) CHECK_FALSE(same_path(found[j].path, c.path));
            }
            // the stats count every path search, at least one per proposal, and every scored pair
            CHECK(stats.path_searches == calls);
            CHECK(stats.path_searches >= static_cast<int>(found.size()));
            if (policy->scores()) CHECK(stats.scored >= static_cast<int>(found.size()));
            if (!policy->scores()) CHECK(stats.scored == 0);
            // a complete search stops short of k only when no vertex has another new path (the vertex
            // policies; the posterior ones try minVertex's first proposal and a fixed number of samples)
            if (proposes_vertices(name) && found.size() < static_cast<std::size_t>(k)) {
              std::vector<PathInfo> known = task.shown;
              for (const Candidate& c : found) known.push_back(c.path);
              CHECK_FALSE(has_new_vertex_path(m.problem, t, m.space, known));
            }
          }
        }
      }
    }
  }
}

TEST_CASE("policy battery: the same seed gives the same proposals, with or without a warm cache") {
  for (const std::string& name : policy_names()) {
    Midway m = midway(4, 1);
    const auto policy = make_policy(complete(name, 2));
    for (int t = 0; t < m.problem.num_tasks(); ++t) {
      INFO("policy " << name << ", task " << t);
      const PathFn path_of = [&](const Eigen::VectorXd& w) { return m.problem.optimal_path(t, w); };
      const TaskView view = view_of(m.tasks[static_cast<std::size_t>(t)], &m.posterior);
      LpCache cache;
      PolicyStats first_stats, second_stats;
      const auto first = policy->propose(m.space, cache, view, path_of, 99, &first_stats);
      const auto second = policy->propose(m.space, cache, view, path_of, 99, &second_stats);
      FeasibleSpace copy = m.space;
      LpCache fresh;
      const auto third = make_policy(complete(name, 2))->propose(copy, fresh, view, path_of, 99);
      REQUIRE(first.size() == second.size());
      REQUIRE(first.size() == third.size());
      for (std::size_t i = 0; i < first.size(); ++i) {
        CHECK(first[i].vertex.w == second[i].vertex.w);
        CHECK(first[i].vertex.w == third[i].vertex.w);
        CHECK(same_path(first[i].path, second[i].path));
        CHECK(same_path(first[i].path, third[i].path));
      }
      CHECK(first_stats.lp_queries == second_stats.lp_queries);
      CHECK(first_stats.path_searches == second_stats.path_searches);
    }
  }
}

TEST_CASE("policy battery: nothing is proposed when every vertex's path has been shown") {
  for (const std::string& name : policy_names()) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      Midway m = midway(seed, 1);
      for (int t = 0; t < m.problem.num_tasks(); ++t) {
        INFO("policy " << name << ", seed " << seed << ", task " << t);
        // the shown paths: the task's own, every vertex's optimal path and every posterior sample's
        std::vector<PathInfo> every = m.tasks[static_cast<std::size_t>(t)].shown;
        for (const Eigen::VectorXd& v : brute_force_vertices(m.space)) every.push_back(m.problem.optimal_path(t, v));
        for (int i = 0; i < m.posterior.size(); ++i) every.push_back(m.problem.optimal_path(t, m.posterior.sample(i)));
        TaskView view;
        for (const PathInfo& p : every) view.shown.push_back(&p);
        view.best = &m.tasks[static_cast<std::size_t>(t)].best_weight;
        view.best_path = &m.tasks[static_cast<std::size_t>(t)].best;
        view.posterior = &m.posterior;
        const PathFn path_of = [&](const Eigen::VectorXd& w) { return m.problem.optimal_path(t, w); };
        LpCache cache;
        CHECK(make_policy(complete(name, 2))->propose(m.space, cache, view, path_of, seed).empty());
      }
    }
  }
}

TEST_CASE("policy battery: every policy returns a weight with a new path while the task has one") {
  for (const std::string& name : policy_names()) {
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
      EnumeratedProblem problem(4, 3, seed, 2, {{0, 11}});
      SessionOptions opt;
      opt.policy = complete(name);
      opt.iterations = 40;
      opt.sample = 0;
      opt.seed = seed;
      opt.learner = small_bayes();
      Session session(problem, opt);
      LinearUser user(hidden_weight(problem, seed + 100));
      const auto policy = make_policy(opt.policy);
      INFO("policy " << name << ", seed " << seed);
      while (!session.done()) {
        FeasibleSpace f = session.space();
        const TaskState& task = session.tasks()[0];
        const bool exists = has_new_vertex_path(problem, 0, f, task.shown);

        // the policy's proposal: non-empty exactly when a new path exists, and valid
        LpCache cache;
        const PathFn path_of = [&](const Eigen::VectorXd& w) { return problem.optimal_path(0, w); };
        const auto found = policy->propose(f, cache, view_of(task, session.posterior()), path_of, seed);
        // a posterior sample's path may be new when no vertex's is
        if (proposes_vertices(name)) CHECK(found.empty() == !exists);
        else if (exists) CHECK_FALSE(found.empty());
        for (const Candidate& c : found) {
          CHECK((proposes_vertices(name) ? f.contains(c.vertex.w) : in_box(f, c.vertex.w)));
          CHECK(same_path(c.path, problem.optimal_path(0, c.vertex.w)));
          for (const PathInfo& s : task.shown) CHECK_FALSE(same_path(s, c.path));
        }

        const auto q = session.next_query();
        if (!q) break;
        session.answer(user.choose(*q, problem));
      }
    }
  }
}

TEST_CASE("policy battery: k weights come with k different paths") {
  EnumeratedProblem problem(4, 3, 5, 3, {{0, 11}});
  const PathInfo initial = problem.optimal_path(0, problem.initial_weights());
  const PathFn path_of = [&](const Eigen::VectorXd& w) { return problem.optimal_path(0, w); };
  const Posterior prior(problem.lower(), problem.upper(), small_bayes().posterior, 5);
  for (const std::string& name : policy_names()) {
    INFO("policy " << name);
    FeasibleSpace f(problem.lower(), problem.upper());
    LpCache cache;
    const Vertex start = f.box_corner(problem.initial_weights());
    TaskView view{{&initial}, &start, &initial, &prior};
    const auto found = make_policy(complete(name, 3))->propose(f, cache, view, path_of, 9);
    if (proposes_vertices(name)) {
      REQUIRE(found.size() == 3);
    } else {
      // as many as there are new paths among minVertex's first and the samples' (all tried here), up to k
      std::vector<PathInfo> pool;
      LpCache fresh;
      for (const Candidate& c : min_vertex(f, fresh, 1, 0, {&initial}, path_of)) pool.push_back(c.path);
      for (int i = 0; i < prior.size(); ++i) {
        const PathInfo p = path_of(prior.sample(i));
        if (!same_path(p, initial) && std::none_of(pool.begin(), pool.end(), [&](const PathInfo& q) { return same_path(p, q); }))
          pool.push_back(p);
      }
      REQUIRE(pool.size() >= 2);
      REQUIRE(found.size() == std::min<std::size_t>(3, pool.size()));
    }
    for (std::size_t i = 0; i < found.size(); ++i) {
      CHECK_FALSE(same_path(found[i].path, initial));
      for (std::size_t j = 0; j < i; ++j) CHECK_FALSE(same_path(found[i].path, found[j].path));
    }
  }
}

// ---- the algorithms, one by one -------------------------------------------------------------------

TEST_CASE("policy: minvertex first proposes argmin 1.w, the weight that ignores penalties and loves roads") {
  EnumeratedProblem problem(4, 3, 3, 2, {{0, 11}});
  FeasibleSpace f(problem.lower(), problem.upper());
  const PathInfo initial = problem.optimal_path(0, problem.initial_weights());
  LpCache cache;
  const PathFn path_of = [&](const Eigen::VectorXd& w) { return problem.optimal_path(0, w); };
  const auto found = min_vertex(f, cache, 1, 0, {&initial}, path_of);
  REQUIRE(found.size() == 1);
  // penalties at 0, the reward at its lower bound
  for (int k = 0; k < problem.dim(); ++k) {
    const ConstraintInfo& c = problem.constraints()[static_cast<std::size_t>(k)];
    CHECK(found[0].vertex.w[k] == (c.penalty ? 0.0 : c.lower));
  }
}

TEST_CASE("policy: vertexsearch stops after i_max vertices") {
  EnumeratedProblem problem(4, 3, 2, 3, {{0, 11}});
  FeasibleSpace f(problem.lower(), problem.upper());
  std::vector<PathInfo> every = problem.all_paths(0);
  std::vector<const PathInfo*> shown;
  for (const PathInfo& p : every) shown.push_back(&p);  // nothing is new
  int searches = 0;
  const PathFn path_of = [&](const Eigen::VectorXd& w) {
    ++searches;
    return problem.optimal_path(0, w);
  };
  const Vertex start = f.box_corner(problem.initial_weights());
  CHECK(vertex_search(f, start, 1, 7, shown, path_of).empty());
  CHECK(searches == 7);
  // unlimited: every vertex of the box once (2^d corners)
  searches = 0;
  CHECK(vertex_search(f, start, 1, 0, shown, path_of).empty());
  CHECK(searches == (1 << problem.dim()));
}

TEST_CASE("policy: the random policy is reproducible from its seed") {
  EnumeratedProblem problem(4, 3, 4, 3, {{0, 11}});
  const PathInfo initial = problem.optimal_path(0, problem.initial_weights());
  const PathFn path_of = [&](const Eigen::VectorXd& w) { return problem.optimal_path(0, w); };
  FeasibleSpace f(problem.lower(), problem.upper());
  const auto a = random_vertices(f, 2, 50, 77, {&initial}, path_of);
  const auto b = random_vertices(f, 2, 50, 77, {&initial}, path_of);
  REQUIRE(a.size() == b.size());
  for (std::size_t i = 0; i < a.size(); ++i) CHECK(a[i].vertex.w == b[i].vertex.w);
}

// ---- maxregret ------------------------------------------------------------------------------------

namespace {

PathInfo hand_path(double time_s, std::vector<int> phi, std::vector<int> edges) {
  PathInfo p;
  p.time_s = time_s;
  p.phi = std::move(phi);
  p.edges = std::move(edges);
  p.hash = hash_edges(p.edges);
  return p;
}

// The largest regret of keeping `best` over the vertices of F whose optimal path is new for the task
// (brute force), or -1 if no vertex has a new path.
double brute_force_max_regret(const EnumeratedProblem& p, int task, const FeasibleSpace& f, const PathInfo& best,
                              const std::vector<PathInfo>& shown) {
  double top = -1.0;
  for (const Eigen::VectorXd& w : brute_force_vertices(f)) {
    const PathInfo path = p.optimal_path(task, w);
    if (std::any_of(shown.begin(), shown.end(), [&](const PathInfo& s) { return same_path(s, path); })) continue;
    top = std::max(top, regret_ratio(best, path, w));
  }
  return top;
}

}  // namespace

TEST_CASE("policy: regret_ratio is the relative excess cost of the kept path for a user's weights") {
  // C_w = t + phi . w with w = (2, -0.5): kept 10 + 3 * 2 + 4 * -0.5 = 14, optimal 8 + 0 + 2 * -0.5 = 7
  const PathInfo kept = hand_path(10.0, {3, 4}, {1, 2, 3});
  const PathInfo optimal = hand_path(8.0, {0, 2}, {4, 5});
  const Eigen::Vector2d w(2.0, -0.5);
  CHECK(regret_ratio(kept, optimal, w) == Approx(1.0));
  // a path against itself, or a better kept path (rounding of a tie), has no regret
  CHECK(regret_ratio(optimal, optimal, w) == 0.0);
  CHECK(regret_ratio(optimal, kept, w) == 0.0);
  // a non-positive optimal cost (negative edges) under a dearer kept path: infinite regret
  const PathInfo free_ride = hand_path(1.0, {0, 4}, {6});
  CHECK(std::isinf(regret_ratio(kept, free_ride, w)));
}

TEST_CASE("policy: maxregret scores each alternative with the regret of keeping the best path, most regretful first") {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    for (const int answers : {0, 2}) {
      Midway m = midway(seed, answers);
      const auto policy = make_policy(complete("maxregret", 3));
      for (int t = 0; t < m.problem.num_tasks(); ++t) {
        INFO("seed " << seed << ", answers " << answers << ", task " << t);
        const TaskState& task = m.tasks[static_cast<std::size_t>(t)];
        const PathFn path_of = [&](const Eigen::VectorXd& w) { return m.problem.optimal_path(t, w); };
        LpCache cache;
        const auto found = policy->propose(m.space, cache, view_of(task, nullptr), path_of, seed);
        for (std::size_t i = 0; i < found.size(); ++i) {
          REQUIRE(found[i].score.has_value());
          CHECK(*found[i].score == Approx(regret_ratio(task.best, found[i].path, found[i].vertex.w)));
          CHECK(*found[i].score >= 0.0);
          if (i > 0) CHECK(*found[i].score <= *found[i - 1].score);
        }
      }
    }
  }
}

TEST_CASE("policy: maxregret nearly always finds the largest regret over the vertices of F on the enumerated problems") {
  // The maximum of the regret over F lies at a vertex; finding it is a search over the vertices (the
  // regret is not concave), which the policy's LPs and refinement approximate. On these small problems
  // (4-5 weights, up to a few dozen vertices) they reach it in 302 of 306 cases (measured when written;
  // the 4 misses find 14-95% of it, mean share 0.995), which the bounds below keep from getting worse unnoticed.
  int compared = 0, exact = 0;
  double share = 0.0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    for (const int answers : {0, 1, 3, 5}) {
      Midway m = midway(seed, answers);
      const auto policy = make_policy(complete("maxregret", 1));
      for (int t = 0; t < m.problem.num_tasks(); ++t) {
        INFO("seed " << seed << ", answers " << answers << ", task " << t);
        const TaskState& task = m.tasks[static_cast<std::size_t>(t)];
        const PathFn path_of = [&](const Eigen::VectorXd& w) { return m.problem.optimal_path(t, w); };
        LpCache cache;
        const auto found = policy->propose(m.space, cache, view_of(task, nullptr), path_of, seed);
        const double top = brute_force_max_regret(m.problem, t, m.space, task.best, task.shown);
        if (top < 0.0) {
          CHECK(found.empty());
          continue;
        }
        REQUIRE(found.size() == 1);
        REQUIRE(found[0].score.has_value());
        const double score = *found[0].score;
        CHECK(score <= top * (1.0 + 1e-9) + 1e-12);
        ++compared;
        exact += score >= top * (1.0 - 1e-9) - 1e-12;
        share += top > 0.0 ? score / top : 1.0;
      }
    }
  }
  INFO(exact << " of " << compared << " exact, mean share " << share / compared);
  CHECK(compared >= 300);
  CHECK(exact >= compared - 6);
  CHECK(share / compared >= 0.99);
}
