// Dijkstra on t(e) + w(e) with integer keys ordering by (cost, edges), and the cost preparation.
#include "planner/search.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include "worlds/errors.h"

namespace aplnav::planner {

std::string to_string_quanta(Quanta q) {
  if (q == 0) return "0";
  const bool negative = q < 0;
  auto u = negative ? static_cast<UnsignedQuanta>(-(q + 1)) + 1 : static_cast<UnsignedQuanta>(q);
  std::string digits;
  while (u > 0) {
    digits.push_back(static_cast<char>('0' + static_cast<int>(u % 10)));
    u /= 10;
  }
  if (negative) digits.push_back('-');
  std::reverse(digits.begin(), digits.end());
  return digits;
}

Quanta to_quanta(double x, const char* what) {
  // the double's fields: x = +-M * 2^(exponent - 1075) with M < 2^53
  std::uint64_t bits = 0;
  std::memcpy(&bits, &x, sizeof bits);
  const int biased = static_cast<int>((bits >> 52) & 0x7ff);
  if (biased >= 1023 + 62) {
    APLNAV_FAIL(std::string("to_quanta: ") + what + " " + std::to_string(x) +
                " is not finite or too large for the planner's fixed point (|x| < 2^62 s)");
  }
  const std::uint64_t fraction = bits & ((std::uint64_t{1} << 52) - 1);
  const std::uint64_t mantissa = biased == 0 ? fraction : fraction | (std::uint64_t{1} << 52);
  const int shift = (biased == 0 ? 1 : biased) - 1075 + kQuantumBits;

  // in quanta: mantissa * 2^shift, exact for shift >= 0, else rounded to nearest, ties to even
  UnsignedQuanta q = 0;
  if (shift >= 0) {
    q = static_cast<UnsignedQuanta>(mantissa) << shift;
  } else if (shift > -64) {
    const int s = -shift;
    std::uint64_t whole = mantissa >> s;
    const std::uint64_t rest = mantissa & ((std::uint64_t{1} << s) - 1);
    const std::uint64_t half = std::uint64_t{1} << (s - 1);
    if (rest > half || (rest == half && (whole & 1) != 0)) ++whole;
    q = whole;
  }
  const auto signed_q = static_cast<Quanta>(q);
  return (bits >> 63) != 0 ? -signed_q : signed_q;
}

double to_seconds(Quanta q) { return std::ldexp(static_cast<double>(q), -kQuantumBits); }

EdgeCosts::EdgeCosts(const LatticeGraph& graph, const ConstraintSet& constraints, const Weights& w) {
  assign(graph, constraints, w);
}

void EdgeCosts::assign(const LatticeGraph& graph, const ConstraintSet& constraints, const Weights& w) {
  if (w.size() != constraints.size()) {
    APLNAV_FAIL("EdgeCosts: " + std::to_string(w.size()) + " weights given for " +
                                std::to_string(constraints.size()) + " constraints");
  }
  if (constraints.num_edges() != graph.num_edges() && constraints.size() > 0) {
    APLNAV_FAIL("EdgeCosts: the constraints belong to a graph with " +
                                std::to_string(constraints.num_edges()) + " edges, not " +
                                std::to_string(graph.num_edges()));
  }
  w_ = w;
  edge_w_q_.clear();
  // W_k, then c_q(e) = T(e) + the W_k of the constraints containing e
  w_q_.resize(static_cast<std::size_t>(w.size()));
  for (int k = 0; k < constraints.size(); ++k) {
    const std::string what = "weight of constraint " + constraints[k].id;
    w_q_[static_cast<std::size_t>(k)] = to_quanta(w[k], what.c_str());
  }
  const Quanta* const wq = w_q_.data();
  const double* const times = graph.edge_times().data();
  if (constraints.size() == 0) {
    finish(graph, [times](int e) { return to_quanta(times[e], "edge time"); });
  } else {
    finish(graph, [&constraints, wq, times](int e) {
      Quanta c = to_quanta(times[e], "edge time");
      for (const int k : constraints.constraints_of_edge(e)) c += wq[k];
      return c;
    });
  }
}

void EdgeCosts::assign_edge_weights(const LatticeGraph& graph, std::span<const double> edge_w) {
  if (edge_w.size() != static_cast<std::size_t>(graph.num_edges())) {
    APLNAV_FAIL("EdgeCosts: " + std::to_string(edge_w.size()) + " edge weights for " +
                                std::to_string(graph.num_edges()) + " edges");
  }
  w_.resize(0);
  w_q_.clear();
  edge_w_q_.resize(edge_w.size());
  for (std::size_t e = 0; e < edge_w.size(); ++e) edge_w_q_[e] = to_quanta(edge_w[e], "edge weight");
  const Quanta* const ewq = edge_w_q_.data();
  const double* const times = graph.edge_times().data();
  finish(graph, [ewq, times](int e) { return to_quanta(times[e], "edge time") + ewq[e]; });
}

Quanta EdgeCosts::edge_cost_q(const LatticeGraph& graph, const ConstraintSet& constraints, int e) const {
  Quanta c = to_quanta(graph.edge_times()[static_cast<std::size_t>(e)], "edge time");
  if (!edge_w_q_.empty()) return c + edge_w_q_[static_cast<std::size_t>(e)];
  APLNAV_DEMAND_MSG(w_q_.size() == static_cast<std::size_t>(constraints.size()),
                    "EdgeCosts::edge_cost_q: the constraints are not the ones the costs were assigned with");
  for (const int k : constraints.constraints_of_edge(e)) c += w_q_[static_cast<std::size_t>(k)];
  return c;
}

template <class CostOf>
void EdgeCosts::finish(const LatticeGraph& graph, const CostOf& cost_of) {
  const std::size_t moves = static_cast<std::size_t>(graph.num_edges()) / 2;
  const int n = graph.num_vertices();
  best_edge_.resize(moves);
  edge_cost_.resize(2 * moves);
  double* const cost = edge_cost_.data();

  // key layout: cost quanta in the high bits, the edge count in the low hop_bits (a path has fewer
  // edges than the graph has vertices)
  const auto vertices = static_cast<std::uint64_t>(std::max(1, n));
  hop_bits_ = std::max(1, static_cast<int>(std::bit_width(vertices)));
  const int h = hop_bits_;

  // the padded slot table of the search; per move the cheaper parallel edge (the full-speed one on
  // exact ties); every cost must be positive for Dijkstra
  int stride = 0;
  for (int u = 0; u < n; ++u) stride = std::max(stride, graph.move_end(u) - graph.move_begin(u));
  stride_ = stride;
  slots_.resize(static_cast<std::size_t>(n) * static_cast<std::size_t>(stride));
  slot_time_.resize(slots_.size());
  const double* const times = graph.edge_times().data();
  const int* const targets = graph.move_targets().data();
  Quanta max_cost = 0;
  for (int u = 0; u < n; ++u) {
    const int begin = graph.move_begin(u), end = graph.move_end(u);
    Slot* const row = slots_.data() + static_cast<std::size_t>(u) * static_cast<std::size_t>(stride);
    double* const row_time = slot_time_.data() + static_cast<std::size_t>(u) * static_cast<std::size_t>(stride);
    for (int m = begin; m < end; ++m) {
      const int full = 2 * m, slow = 2 * m + 1;
      const Quanta c_full = cost_of(full), c_slow = cost_of(slow);
      cost[full] = to_seconds(c_full);
      cost[slow] = to_seconds(c_slow);
      if (c_full <= 0 || c_slow <= 0) {
        const int e = c_full <= 0 ? full : slow;
        const Edge& edge = graph.edges()[static_cast<std::size_t>(e)];
        APLNAV_FAIL("EdgeCosts: edge " + std::to_string(e) + " (" + std::to_string(edge.from) + "->" +
                    std::to_string(edge.to) + ") gets cost " + std::to_string(cost[e]) +
                    " s <= 0: the weights lie outside their bounds");
      }
      const bool use_slow = c_slow < c_full;
      const int e = use_slow ? slow : full;
      const Quanta c = use_slow ? c_slow : c_full;
      best_edge_[static_cast<std::size_t>(m)] = e;
      max_cost = std::max(max_cost, c);
      const auto key = (static_cast<SearchWorkspace::Key>(c) << h) + 1;
      row[m - begin] = {static_cast<std::uint64_t>(key), static_cast<std::uint64_t>(key >> 64), targets[m], e};
      row_time[m - begin] = times[e];
    }
    for (int j = end - begin; j < stride; ++j) {
      row[j] = {1, 0, n, -1};
      row_time[j] = 0.0;
    }
  }

  // no key overflows: a settled cost is that of a simple path (fewer than n edges), so every key the
  // search forms is below n * max_cost in its cost bits
  const SearchWorkspace::Key limit = (SearchWorkspace::Key{1} << (128 - h)) / vertices;
  if (static_cast<SearchWorkspace::Key>(max_cost) >= limit) {
    APLNAV_FAIL("EdgeCosts: the largest edge cost " + std::to_string(to_seconds(max_cost)) + " s times the " +
                std::to_string(vertices) + " vertices exceeds what the search's 128-bit keys hold (" +
                std::to_string(to_seconds(static_cast<Quanta>(limit))) + " s per edge at most, with quanta of "
                "2^-60 s and " + std::to_string(h) + " bits for edge counts): the weights are far too large");
  }
}

void SearchWorkspace::reset(int num_vertices) {
  const std::size_t n = static_cast<std::size_t>(num_vertices);
  if (key_.size() != n + 1) {
    parent_.assign(n + 1, -1);
    time_.assign(n + 1, 0.0);
    heap_pos_.assign(n + 1, -1);
  }
  // one more entry: the sentinel vertex the padding slots point at, whose key 0 is never improved
  key_.assign(n + 1, kUnreached);
  key_[n] = 0;
  heap_.clear();
  settled_.clear();
}

namespace {

using Item = SearchWorkspace::HeapItem;

// heap entries, ordered by key: (cost, edges)
using Key = SearchWorkspace::Key;
inline Item make_item(Key key, int vertex) {
  return Item{static_cast<std::uint64_t>(key), static_cast<std::uint64_t>(key >> 64), static_cast<std::uint64_t>(vertex)};
}
inline Key item_key(Item item) { return item.key(); }
inline int item_vertex(Item item) { return static_cast<int>(item.vertex); }
// a < b as 0 or 1 without branches (the order of heap children is unpredictable)
inline std::size_t less(Item a, Item b) {
  return static_cast<std::size_t>(a.key() < b.key());
}

}  // namespace

void run_dijkstra(const LatticeGraph& graph, const EdgeCosts& costs, int source, int target, SearchWorkspace& ws) {
  ws.reset(graph.num_vertices());
  ws.hop_bits_ = costs.hop_bits();
  Key* const key = ws.key_.data();
  int* const parent = ws.parent_.data();
  double* const time = ws.time_.data();
  const EdgeCosts::Slot* const slots = costs.slots().data();
  const double* const slot_time = costs.slot_times().data();
  const std::size_t stride = static_cast<std::size_t>(costs.stride());
  std::vector<int>& settled = ws.settled_;
  std::vector<Item>& heap = ws.heap_;
  int* const pos = ws.heap_pos_.data();

  // an indexed 4-ary min-heap with decrease-key: each queued vertex has one entry, pos[] finds it.
  // Children are compared branch-free, and a pop moves the hole down to a leaf along the smallest
  // children before placing the last item (bottom-up), saving a comparison and an unpredictable
  // branch per level.
  auto sift_up = [&heap, pos](std::size_t i, Item item) {
    Item* const h = heap.data();
    while (i > 0) {
      const std::size_t p = (i - 1) >> 2;
      if (!(item < h[p])) break;
      h[i] = h[p];
      pos[item_vertex(h[i])] = static_cast<int>(i);
      i = p;
    }
    h[i] = item;
    pos[item_vertex(item)] = static_cast<int>(i);
  };
  auto push = [&](Item item, bool queued) {
    if (queued) {
      sift_up(static_cast<std::size_t>(pos[item_vertex(item)]), item);
    } else {
      heap.push_back(item);
      sift_up(heap.size() - 1, item);
    }
  };
  auto pop = [&]() {
    const Item top = heap.front();
    const Item last = heap.back();
    heap.pop_back();
    const std::size_t n = heap.size();
    if (n > 0) {
      Item* const h = heap.data();
      std::size_t i = 0;
      for (;;) {
        const std::size_t c = 4 * i + 1;
        if (c + 4 > n) break;
        const std::size_t b01 = c + less(h[c + 1], h[c]);
        const std::size_t b23 = c + 2 + less(h[c + 3], h[c + 2]);
        const std::size_t best = b01 ^ ((b01 ^ b23) & (std::size_t{0} - less(h[b23], h[b01])));
        h[i] = h[best];
        pos[item_vertex(h[i])] = static_cast<int>(i);
        i = best;
      }
      // a node with fewer than four children
      const std::size_t c = 4 * i + 1;
      if (c < n) {
        std::size_t best = c;
        for (std::size_t j = c + 1; j < n; ++j) best = h[j] < h[best] ? j : best;
        h[i] = h[best];
        pos[item_vertex(h[i])] = static_cast<int>(i);
        i = best;
      }
      sift_up(i, last);
    }
    return top;
  };

  key[source] = 0;
  parent[source] = -1;
  time[source] = 0.0;
  push(make_item(0, source), false);
  while (!heap.empty()) {
    const Item item = pop();
    const int u = item_vertex(item);
    const Key key_u = item_key(item);
    settled.push_back(u);
    if (u == target) break;

    // relax the moves of u (settled vertices never improve: costs are positive); every vertex has
    // `stride` slots, so the loop has a fixed length (unrolled for the 16- and 8-connected lattices)
    const double time_u = time[u];
    const EdgeCosts::Slot* const row = slots + static_cast<std::size_t>(u) * stride;
    const double* const row_time = slot_time + static_cast<std::size_t>(u) * stride;
    auto relax = [&](std::size_t j) {
      const EdgeCosts::Slot& slot = row[j];
      const Key k = key_u + ((static_cast<Key>(slot.key_hi) << 64) | slot.key_lo);
      const Key old = key[slot.target];
      if (k >= old) return;
      key[slot.target] = k;
      parent[slot.target] = slot.edge;
      time[slot.target] = time_u + row_time[j];
      push(make_item(k, slot.target), old != SearchWorkspace::kUnreached);
    };
    if (stride == 16) {
#pragma GCC unroll 16
      for (std::size_t j = 0; j < 16; ++j) relax(j);
    } else if (stride == 8) {
#pragma GCC unroll 8
      for (std::size_t j = 0; j < 8; ++j) relax(j);
    } else {
      for (std::size_t j = 0; j < stride; ++j) relax(j);
    }
  }
}

void shortest_path_tree(const LatticeGraph& graph, const EdgeCosts& costs, int source, SearchWorkspace& workspace) {
  if (source < 0 || source >= graph.num_vertices()) {
    APLNAV_FAIL("shortest_path_tree: source " + std::to_string(source) + " is not a vertex");
  }
  run_dijkstra(graph, costs, source, -1, workspace);
}

void describe_path(const ConstraintSet& constraints, const EdgeCosts& costs, const LatticeGraph& graph, Path& path) {
  // exact sums in quanta, then rounded once
  path.time_q = 0;
  path.cost_q = 0;
  for (const int e : path.edges) {
    path.time_q += to_quanta(graph.edge(e).time_s, "edge time");
    path.cost_q += costs.edge_cost_q(graph, constraints, e);
  }
  path.time_s = to_seconds(path.time_q);
  path.cost = to_seconds(path.cost_q);
  path.phi = constraints.phi(path.edges);
  path.violated.clear();
  path.roads.clear();
  for (int k = 0; k < constraints.size(); ++k) {
    if (path.phi[static_cast<std::size_t>(k)] == 0) continue;
    (constraints[k].kind == ConstraintKind::kPenalty ? path.violated : path.roads).push_back(k);
  }
}

std::optional<Path> shortest_path(const LatticeGraph& graph, const ConstraintSet& constraints, const EdgeCosts& costs,
                                  int source, int target, SearchWorkspace& workspace) {
  const int n = graph.num_vertices();
  if (source < 0 || source >= n || target < 0 || target >= n) {
    APLNAV_FAIL("shortest_path: vertex " + std::to_string(source < 0 || source >= n ? source : target) +
                                " is not in the graph of " + std::to_string(n) + " vertices");
  }
  run_dijkstra(graph, costs, source, target, workspace);
  if (!workspace.reached(target)) return std::nullopt;

  // walk the parent edges back from the target
  Path path;
  for (int v = target; v != source;) {
    const int e = workspace.parent_edge(v);
    path.edges.push_back(e);
    v = graph.edge(e).from;
  }
  std::reverse(path.edges.begin(), path.edges.end());
  path.vertices.reserve(path.edges.size() + 1);
  path.vertices.push_back(source);
  for (const int e : path.edges) path.vertices.push_back(graph.edge(e).to);
  describe_path(constraints, costs, graph, path);
  return path;
}

std::optional<Path> shortest_path(const LatticeGraph& graph, const ConstraintSet& constraints, const Weights& w,
                                  int source, int target, SearchWorkspace& workspace) {
  workspace.costs.assign(graph, constraints, w);
  return shortest_path(graph, constraints, workspace.costs, source, target, workspace);
}

std::vector<Waypoint> waypoints(const LatticeGraph& graph, const Path& path) {
  std::vector<Waypoint> out;
  out.reserve(path.vertices.size());
  for (std::size_t i = 0; i < path.vertices.size(); ++i) {
    Waypoint wp;
    wp.position_m = graph.position(path.vertices[i]);
    wp.speed_mps = i < path.edges.size() ? graph.edge(path.edges[i]).speed_mps : 0.0;
    out.push_back(wp);
  }
  return out;
}

}  // namespace aplnav::planner
