// Optimal paths on the doubly weighted multigraph for any weight vector (paper eq. 1): Dijkstra on
// c(e) = t(e) + w(e), deterministic, re-entrant. Description apart from state: EdgeCosts is the
// immutable cost of every edge for one weight vector (shareable between threads), SearchWorkspace is
// the mutable per-thread scratch memory (reuse one per thread: no allocation per query).
//
// Exact costs. Every edge time t(e) and every weight w_k is turned into a whole number of quanta of
// kQuantum_s = 2^-60 s (about 0.87 attoseconds), and costs are sums of these integers in 128 bits:
//   c_q(e) = T(e) + sum over the constraints k containing e of W_k,  C_q(P) = sum of c_q(e) over P,
// with T(e) = to_quanta(t(e)) and W_k = to_quanta(w_k). A double of magnitude at least 2^-8 s (3.9 ms)
// is a multiple of 2^-60, so it is represented exactly; smaller magnitudes are rounded to the nearest
// quantum (ties to even). Lattice edge times are at least spacing / v_max (0.06 s at the finest lattice
// the graph cap allows), so every edge time is exact, and the costs the search compares are the exact
// sums of the doubles it was given: no rounding, whatever the order of summation. In particular a
// slow edge at half speed (time exactly twice its full-speed twin's, as the graph builds it outside
// speed zones of other factors) costs exactly two full-speed edges of the same length; a slow edge
// in a zone of factor f takes length / (f v_max), at least the full-speed time, so also exact; and
// paths with the same edges in another order, or with
// different edges of the same kinds, cost exactly the same. Only weights below 2^-8 s in magnitude
// (rewards and penalties close to 0) are rounded, each by at most 2^-61 s: the planner then plans for
// those rounded weights, exactly.
// Overflow: a key holds the cost in the high bits and the edge count in the low ones (below); the
// a-priori bound (largest edge cost) x (vertex count) must fit the cost bits, else assign() throws an
// error giving the numbers. On the facility with penalties at u (about 1.7e5 s) the bound is about 2e9 s
// against a limit near 1.7e13 s (12 bits for edge counts); at the 2 million lattice point cap, 1e13 s
// against 2.8e14 s.
//
// Ties. The search compares paths by (cost, number of edges), both exact: of two paths with equal cost
// the one with fewer edges wins. Paths equal in both are decided by a fixed order: the deterministic
// order of the search itself (moves relaxed in CSR order, i.e. by heading; the first-found of equally
// good parents kept; the full-speed edge before the slow one; the heap's order among equal keys),
// so the result is a function of the graph and the weights only, the same on every call, thread and
// machine. tests/planner/search_test.cc checks all of this against a Bellman-Ford in exact rationals
// (Boost.Multiprecision) that enumerates every optimal path.
//
// Speed: one single-source search on the facility (3173 vertices, 84796 edges) takes about 0.2 ms
// of CPU, preparing the costs of a new weight vector about 0.3 ms (bench/planner_bench.cc).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "planner/constraints.h"
#include "planner/lattice_graph.h"

namespace aplnav::planner {

// A cost or time as a whole number of quanta (see the file comment): GCC's 128-bit integers
// (__extension__ keeps -Wpedantic quiet about them).
__extension__ typedef __int128 Quanta;
__extension__ typedef unsigned __int128 UnsignedQuanta;
// The quantum: 2^-60 s.
inline constexpr int kQuantumBits = 60;
inline constexpr double kQuantum_s = 0x1p-60;

// x [s] in quanta: exact for |x| >= 2^-8 s (and for every multiple of 2^-60), else rounded to the
// nearest quantum, ties to even.
// @throws InternalError naming `what` if x is not finite or |x| >= 2^62 s (it would not fit).
Quanta to_quanta(double x_s, const char* what = "value");
// q quanta in seconds, rounded to the nearest double.
double to_seconds(Quanta q);
// q as a decimal integer (for messages and tests).
std::string to_string_quanta(Quanta q);

// c(e) = t(e) + w(e) for every edge under one weight vector, and per move the cheaper parallel edge.
class EdgeCosts {
 public:
  EdgeCosts() = default;
  // Same as assign().
  EdgeCosts(const LatticeGraph& graph, const ConstraintSet& constraints, const Weights& w);

  // Computes the costs for weights w (one per constraint), reusing this object's memory.
  // @throws InternalError if w.size() != constraints.size(), if the constraint set belongs to
  //   a graph with another edge count, if some edge cost is not positive or a weight not finite (weights
  //   far outside the bounds; within the bounds this cannot happen, see constraints.h), or if the
  //   largest edge cost times the vertex count does not fit the keys (the message gives the numbers).
  void assign(const LatticeGraph& graph, const ConstraintSet& constraints, const Weights& w);
  // Costs for explicit per-edge weights w(e) (size graph.num_edges()), e.g. for tests; c_q(e) =
  // to_quanta(t(e)) + to_quanta(w(e)).
  // @throws InternalError as assign().
  void assign_edge_weights(const LatticeGraph& graph, std::span<const double> edge_w);

  // c(e) [s]: the exact c_q(e) rounded to a double.
  double edge_cost(int e) const { return edge_cost_[static_cast<std::size_t>(e)]; }
  // The cheaper edge of move m (the full-speed one, 2m, on exact ties).
  int best_edge(int m) const { return best_edge_[static_cast<std::size_t>(m)]; }
  // Cost of the cheaper edge of move m [s].
  double move_cost(int m) const { return edge_cost_[static_cast<std::size_t>(best_edge(m))]; }
  // The exact cost of edge e in quanta (recomputed from the graph, the constraints and the weights).
  Quanta edge_cost_q(const LatticeGraph& graph, const ConstraintSet& constraints, int e) const;
  int hop_bits() const { return hop_bits_; }
  // The quantum [s], 2^-60 (kept for callers that convert).
  double quantum_s() const { return kQuantum_s; }
  int num_edges() const { return static_cast<int>(edge_cost_.size()); }
  const Weights& weights() const { return w_; }  // the w assigned (empty for edge weights)
  // The weights in quanta, W_k (empty for edge weights).
  const std::vector<Quanta>& weights_q() const { return w_q_; }
  // The per-edge weights in quanta when set by assign_edge_weights (else empty).
  const std::vector<Quanta>& edge_weights_q() const { return edge_w_q_; }

  // What the search reads (internal). Every vertex u owns `stride` slots from u * stride: its moves in
  // CSR order, then padding that points at the sentinel vertex num_vertices (which never improves).
  // A slot holds the key (c_q << hop_bits) + 1 as two 64-bit halves, so that adding keys adds costs and
  // edge counts at once and comparing keys compares (cost, edges) lexicographically; the target vertex;
  // the cheaper edge.
  struct Slot {
    std::uint64_t key_lo;
    std::uint64_t key_hi;
    int target;
    int edge;
  };
  const std::vector<Slot>& slots() const { return slots_; }
  // t(e) of each slot's edge [s].
  const std::vector<double>& slot_times() const { return slot_time_; }
  int stride() const { return stride_; }

 private:
  // Fills best edges, slots and the double costs from the exact cost of each edge (cost_of(e)).
  template <class CostOf>
  void finish(const LatticeGraph& graph, const CostOf& cost_of);

  Weights w_;
  std::vector<Quanta> w_q_;
  std::vector<Quanta> edge_w_q_;
  std::vector<double> edge_cost_;
  std::vector<int> best_edge_;
  std::vector<Slot> slots_;
  std::vector<double> slot_time_;
  int stride_ = 0;
  int hop_bits_ = 1;
};

// An optimal path with what the learner and the interface show about it.
struct Path {
  std::vector<int> vertices;  // v_1 .. v_{k+1}
  std::vector<int> edges;     // e_1 .. e_k (which of the parallel edges)
  double time_s = 0.0;        // t(P) = sum of t(e): the exact time_q rounded to a double
  double cost = 0.0;          // C(P) = sum of t(e) + w(e) = t(P) + phi(P) . w: the exact cost_q rounded
  Quanta time_q = 0;          // t(P) in quanta, exact
  Quanta cost_q = 0;          // C(P) in quanta, exact: what the search minimised
  std::vector<int> phi;       // phi(P): edges of P in each constraint E_k (eq. 2); size d
  std::vector<int> violated;  // penalty constraints with phi > 0, ascending
  std::vector<int> roads;     // reward constraints with phi > 0 (roads used), ascending
};

// Per-thread scratch memory of the search. Not shared between threads; reuse it across queries.
class SearchWorkspace {
 public:
  SearchWorkspace() = default;

  // After a search: whether v was reached, and its cost, duration and edge count. These are final for
  // the settled vertices (every vertex after shortest_path_tree(), the target after shortest_path()).
  bool reached(int v) const { return key_[static_cast<std::size_t>(v)] != kUnreached; }
  double time_s(int v) const { return time_[static_cast<std::size_t>(v)]; }
  Quanta cost_q(int v) const { return static_cast<Quanta>(key_[static_cast<std::size_t>(v)] >> hop_bits_); }
  int hops(int v) const {
    return static_cast<int>(key_[static_cast<std::size_t>(v)] & ((Key{1} << hop_bits_) - 1));
  }
  // The edge through which v was reached, -1 for the source.
  int parent_edge(int v) const { return parent_[static_cast<std::size_t>(v)]; }
  // Vertices settled by the last search, in settling order.
  const std::vector<int>& settled() const { return settled_; }

  // A cost buffer the convenience overloads use, so that they allocate nothing after the first call.
  EdgeCosts costs;

  // A search key: (cost in quanta << hop bits) + edges.
  using Key = UnsignedQuanta;
  // An entry of the search's heap (internal), ordered by key alone, kept in two 64-bit halves so that
  // an entry takes 24 bytes, not the 32 an aligned 128-bit member would.
  struct HeapItem {
    std::uint64_t key_lo;
    std::uint64_t key_hi;
    std::uint64_t vertex;
    Key key() const { return (static_cast<Key>(key_hi) << 64) | key_lo; }
    bool operator<(const HeapItem& o) const { return key() < o.key(); }
  };

 private:
  friend void run_dijkstra(const LatticeGraph&, const EdgeCosts&, int, int, SearchWorkspace&);
  void reset(int num_vertices);

  static constexpr Key kUnreached = ~Key{0};
  std::vector<Key> key_;
  std::vector<int> parent_;
  std::vector<double> time_;
  std::vector<HeapItem> heap_;
  std::vector<int> heap_pos_;  // index of each queued vertex in heap_
  std::vector<int> settled_;
  int hop_bits_ = 1;
};

// Dijkstra from source until target is settled (target -1: every vertex). Results in `workspace`.
// @pre source (and target if >= 0) are vertices of the graph, costs were assigned for this graph.
void run_dijkstra(const LatticeGraph& graph, const EdgeCosts& costs, int source, int target,
                  SearchWorkspace& workspace);

// The optimal path from source to target under `costs`, nullopt if target is unreachable (cannot
// happen on graphs from build_lattice_graph). source == target gives the path without edges.
// @throws InternalError if source or target is not a vertex.
std::optional<Path> shortest_path(const LatticeGraph& graph, const ConstraintSet& constraints,
                                  const EdgeCosts& costs, int source, int target, SearchWorkspace& workspace);

// Same, for weights w (one per constraint); the costs go to workspace.costs.
// @throws InternalError as EdgeCosts::assign and for bad vertices.
std::optional<Path> shortest_path(const LatticeGraph& graph, const ConstraintSet& constraints,
                                  const Weights& w, int source, int target, SearchWorkspace& workspace);

// Fills t(P), cost, phi, violated and roads of a path whose vertices and edges are set.
void describe_path(const ConstraintSet& constraints, const EdgeCosts& costs, const LatticeGraph& graph, Path& path);

// Single-source search over all vertices: afterwards workspace.reached(v), time_s(v), cost_q(v),
// hops(v) and parent_edge(v) describe the optimal path to every v.
void shortest_path_tree(const LatticeGraph& graph, const EdgeCosts& costs, int source, SearchWorkspace& workspace);

// A path as the simulation drives it: the vertex positions and, for each segment, its planned speed.
struct Waypoint {
  Vec2 position_m = Vec2::Zero();
  double speed_mps = 0.0;  // speed on the segment from this waypoint to the next; 0 on the last one
};
std::vector<Waypoint> waypoints(const LatticeGraph& graph, const Path& path);

}  // namespace aplnav::planner
