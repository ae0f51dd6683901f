// Policies that propose new weights for one task (paper section 3.4): vertexSearch (Algorithm 1),
// minVertex (Algorithm 2), and a random vertex of F as a baseline. A proposed weight is new when the
// task's optimal path for it differs from every path already shown for the task ("w not in W" of
// Algorithms 1 and 2 read as in NOTES-paper.md: equivalence is decided on paths), and from the other
// weights proposed in the same call.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "learning/feasible_space.h"
#include "learning/problem.h"

namespace aplnav::learning {

enum class PolicyKind { kMinVertex, kVertexSearch, kRandom };

const char* to_string(PolicyKind kind);  // "minvertex" | "vertexsearch" | "random"
// @throws InputError naming the accepted spellings.
PolicyKind policy_from_string(const std::string& name);

struct PolicyOptions {
  PolicyKind kind = PolicyKind::kMinVertex;
  int k = 1;       // weights to return (Algorithm 3 asks for 1)
  int i_max = 50;  // vertexSearch: vertices popped from the open list (<= 0: until it is empty);
                   // random: vertices drawn (<= 0: 50)
};

// A proposed weight with the task's optimal path for it.
struct Candidate {
  Vertex vertex;
  PathInfo path;
};

// Counters of the work a policy did for its tasks. They do not depend on how tasks are spread over
// threads (an LP answered from a worker's cache counts as asked), so they may be logged.
struct PolicyStats {
  int lp_queries = 0;  // LP optima asked for
  int path_searches = 0;
  int vertices_expanded = 0;
};

// Memo of LP optima over one unchanged F, shared by the tasks of one query selection: minVertex asks
// every task for argmin 1.w and for the same few search directions. Not thread-safe (one per worker).
class LpCache {
 public:
  std::optional<Vertex> minimize(FeasibleSpace& space, const Eigen::VectorXd& c, PolicyStats* stats);

 private:
  std::map<std::vector<double>, std::optional<Vertex>> memo_;
};

// The optimal path of the task at hand for a weight.
using PathFn = std::function<PathInfo(const Eigen::VectorXd& w)>;

// What a policy knows of one task.
struct TaskView {
  std::vector<const PathInfo*> shown;  // W_i as paths: every path shown for the task, the best included
  const Vertex* best = nullptr;        // w_best, the weight of the current best path (may have left F)
};

// Algorithm 1: depth-first search over adjacent vertices of F from `start`, collecting up to k new
// weights within i_max pops. Line 11's "w~ is not labelled as discovered" is read as "w' is not".
std::vector<Candidate> vertex_search(FeasibleSpace& space, const Vertex& start, int k, int i_max,
                                     const std::vector<const PathInfo*>& shown, const PathFn& path_of,
                                     PolicyStats* stats = nullptr);

// Algorithm 2: w^ = argmin 1.w over F (bounds included); then for every constraint i with
// phi_i(P(w^)) > 0, in index order, the direction c = 1 with c_i = -1 (maximise w_i, minimise the
// rest); then vertexSearch from w^ for what is still missing.
std::vector<Candidate> min_vertex(FeasibleSpace& space, LpCache& cache, int k, int i_max,
                                  const std::vector<const PathInfo*>& shown, const PathFn& path_of,
                                  PolicyStats* stats = nullptr);

// The baseline: vertices of F minimising random objectives (each c_k standard normal divided by the
// width of [l_k, u_k], so that every weight counts alike), up to i_max draws, until k are new.
std::vector<Candidate> random_vertices(FeasibleSpace& space, int k, int i_max, std::uint64_t seed,
                                       const std::vector<const PathInfo*>& shown, const PathFn& path_of,
                                       PolicyStats* stats = nullptr);

// The policy of `options` for one task. vertexSearch starts from the vertex nearest w_best
// (FeasibleSpace::vertex_near), or from argmin 1.w when the task has no best weight yet.
// `seed` feeds the random policy only.
std::vector<Candidate> propose(const PolicyOptions& options, FeasibleSpace& space, LpCache& cache,
                               const TaskView& task, const PathFn& path_of, std::uint64_t seed,
                               PolicyStats* stats = nullptr);

}  // namespace aplnav::learning
