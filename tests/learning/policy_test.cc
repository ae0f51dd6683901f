// Tests of the policies (learning/policy.h), one battery run over every policy.
#include "learning/policy.h"

#include <catch2/catch.hpp>

#include "learning/session.h"
#include "learning/users.h"
#include "tests/learning/enumerated_problem.h"

using namespace aplnav::learning;
using aplnav::learning::testing::brute_force_vertices;
using aplnav::learning::testing::EnumeratedProblem;
using aplnav::learning::testing::hidden_weight;

namespace {

const PolicyKind kAll[] = {PolicyKind::kMinVertex, PolicyKind::kVertexSearch, PolicyKind::kRandom};

PolicyOptions complete(PolicyKind kind) {
  PolicyOptions o;
  o.kind = kind;
  o.k = 1;
  o.i_max = kind == PolicyKind::kRandom ? 400 : 0;  // unlimited search; many random draws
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

}  // namespace

TEST_CASE("policy: names round-trip and a wrong name is an input error") {
  for (PolicyKind k : kAll) CHECK(policy_from_string(to_string(k)) == k);
  CHECK_THROWS_WITH(policy_from_string("greedy"), Catch::Contains("minvertex, vertexsearch or random"));
}

TEST_CASE("policy: every policy returns a weight with a new path while the task has one") {
  for (PolicyKind kind : kAll) {
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
      EnumeratedProblem problem(4, 3, seed, 2, {{0, 11}});
      SessionOptions opt;
      opt.policy = complete(kind);
      opt.iterations = 40;
      opt.sample = 0;
      opt.seed = seed;
      Session session(problem, opt);
      LinearUser user(hidden_weight(problem, seed + 100));
      INFO("policy " << to_string(kind) << ", seed " << seed);
      while (!session.done()) {
        FeasibleSpace f = session.space();
        const TaskState& task = session.tasks()[0];
        const bool exists = has_new_vertex_path(problem, 0, f, task.shown);

        // the policy's proposal: non-empty exactly when a new path exists, and valid
        TaskView view;
        for (const PathInfo& s : task.shown) view.shown.push_back(&s);
        view.best = &task.best_weight;
        LpCache cache;
        const PathFn path_of = [&](const Eigen::VectorXd& w) { return problem.optimal_path(0, w); };
        const auto found = propose(opt.policy, f, cache, view, path_of, seed);
        CHECK(found.empty() == !exists);
        for (const Candidate& c : found) {
          CHECK(f.contains(c.vertex.w));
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

TEST_CASE("policy: k weights come with k different paths") {
  EnumeratedProblem problem(4, 3, 5, 3, {{0, 11}});
  const PathInfo initial = problem.optimal_path(0, problem.initial_weights());
  const PathFn path_of = [&](const Eigen::VectorXd& w) { return problem.optimal_path(0, w); };
  for (PolicyKind kind : kAll) {
    INFO("policy " << to_string(kind));
    FeasibleSpace f(problem.lower(), problem.upper());
    LpCache cache;
    PolicyOptions o = complete(kind);
    o.k = 3;
    const Vertex start = f.box_corner(problem.initial_weights());
    TaskView view{{&initial}, &start};
    const auto found = propose(o, f, cache, view, path_of, 9);
    REQUIRE(found.size() == 3);
    for (std::size_t i = 0; i < found.size(); ++i) {
      CHECK_FALSE(same_path(found[i].path, initial));
      for (std::size_t j = 0; j < i; ++j) CHECK_FALSE(same_path(found[i].path, found[j].path));
    }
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
