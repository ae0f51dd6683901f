// Dijkstra on t(e) + w(e) with integer costs and (cost, edges, vertex) ordering.
#include "planner/search.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace aplnav::planner {

EdgeCosts::EdgeCosts(const LatticeGraph& graph, const ConstraintSet& constraints, std::span<const double> w) {
  assign(graph, constraints, w);
}

void EdgeCosts::assign(const LatticeGraph& graph, const ConstraintSet& constraints, std::span<const double> w) {
  if (w.size() != static_cast<std::size_t>(constraints.size())) {
    throw std::invalid_argument("EdgeCosts: " + std::to_string(w.size()) + " weights given for " +
                                std::to_string(constraints.size()) + " constraints");
  }
  if (constraints.num_edges() != graph.num_edges() && constraints.size() > 0) {
    throw std::invalid_argument("EdgeCosts: the constraints belong to a graph with " +
                                std::to_string(constraints.num_edges()) + " edges, not " +
                                std::to_string(graph.num_edges()));
  }
  w_.assign(w.begin(), w.end());
  const std::size_t n = static_cast<std::size_t>(graph.num_edges());
  edge_cost_.resize(n);
  const bool any = constraints.size() > 0;
  for (std::size_t e = 0; e < n; ++e) {
    double c = graph.edges()[e].time_s;
    if (any) {
      for (const int k : constraints.constraints_of_edge(static_cast<int>(e))) c += w[static_cast<std::size_t>(k)];
    }
    edge_cost_[e] = c;
  }
  finish(graph);
}

void EdgeCosts::assign_edge_weights(const LatticeGraph& graph, std::span<const double> edge_w) {
  if (edge_w.size() != static_cast<std::size_t>(graph.num_edges())) {
    throw std::invalid_argument("EdgeCosts: " + std::to_string(edge_w.size()) + " edge weights for " +
                                std::to_string(graph.num_edges()) + " edges");
  }
  w_.clear();
  edge_cost_.resize(edge_w.size());
  for (std::size_t e = 0; e < edge_w.size(); ++e) edge_cost_[e] = graph.edges()[e].time_s + edge_w[e];
  finish(graph);
}

void EdgeCosts::finish(const LatticeGraph& graph) {
  // every cost must be finite and positive for Dijkstra
  double max_cost = 0.0;
  for (std::size_t e = 0; e < edge_cost_.size(); ++e) {
    const double c = edge_cost_[e];
    if (!(c > 0.0) || !std::isfinite(c)) {
      const Edge& edge = graph.edges()[e];
      throw std::invalid_argument("EdgeCosts: edge " + std::to_string(e) + " (" + std::to_string(edge.from) + "->" +
                                  std::to_string(edge.to) + ") gets cost " + std::to_string(c) +
                                  " <= 0 or not finite: the weights lie outside their bounds");
    }
    max_cost = std::max(max_cost, c);
  }

  // the cheaper parallel edge of each move
  const std::size_t moves = edge_cost_.size() / 2;
  best_half_.resize(moves);
  for (std::size_t m = 0; m < moves; ++m) best_half_[m] = edge_cost_[2 * m + 1] < edge_cost_[2 * m] ? 1 : 0;

  // quantum: 1 ns unless a path over every vertex could overflow 62 bits
  const double limit = std::ldexp(1.0, 62);
  const double vertices = std::max(1, graph.num_vertices());
  quantum_s_ = std::max(1e-9, max_cost * vertices / limit);
  move_cost_q_.resize(moves);
  for (std::size_t m = 0; m < moves; ++m) {
    const double c = edge_cost_[2 * m + best_half_[m]];
    move_cost_q_[m] = std::max<std::int64_t>(1, std::llround(c / quantum_s_));
  }
}

void SearchWorkspace::reset(int num_vertices) {
  const std::size_t n = static_cast<std::size_t>(num_vertices);
  if (dist_.size() != n) {
    dist_.assign(n, 0);
    hops_.assign(n, 0);
    parent_.assign(n, -1);
    time_.assign(n, 0.0);
    stamp_.assign(n, 0);
    done_.assign(n, 0);
    epoch_ = 0;
  }
  if (++epoch_ == 0) {  // wrapped: clear the stamps
    std::fill(stamp_.begin(), stamp_.end(), 0);
    std::fill(done_.begin(), done_.end(), 0);
    epoch_ = 1;
  }
  heap_.clear();
  settled_.clear();
}

namespace {

// heap order: (cost, hops, vertex) ascending
inline bool before(std::int64_t ca, int ha, int va, std::int64_t cb, int hb, int vb) {
  if (ca != cb) return ca < cb;
  if (ha != hb) return ha < hb;
  return va < vb;
}

}  // namespace

void run_dijkstra(const LatticeGraph& graph, const EdgeCosts& costs, int source, int target, SearchWorkspace& ws) {
  using Item = SearchWorkspace::HeapItem;
  ws.reset(graph.num_vertices());
  const std::uint32_t epoch = ws.epoch_;
  std::int64_t* dist = ws.dist_.data();
  int* hops = ws.hops_.data();
  int* parent = ws.parent_.data();
  double* time = ws.time_.data();
  std::uint32_t* stamp = ws.stamp_.data();
  std::uint32_t* done = ws.done_.data();
  const int* offsets = graph.move_offsets().data();
  const int* targets = graph.move_targets().data();
  const Edge* edges = graph.edges().data();
  std::vector<Item>& heap = ws.heap_;

  auto push = [&heap](Item item) {
    // sift up
    std::size_t i = heap.size();
    heap.push_back(item);
    while (i > 0) {
      const std::size_t p = (i - 1) / 2;
      if (!before(item.cost, item.hops, item.vertex, heap[p].cost, heap[p].hops, heap[p].vertex)) break;
      heap[i] = heap[p];
      i = p;
    }
    heap[i] = item;
  };
  auto pop = [&heap]() {
    const Item top = heap.front();
    const Item last = heap.back();
    heap.pop_back();
    const std::size_t n = heap.size();
    if (n > 0) {
      // sift down
      std::size_t i = 0;
      for (;;) {
        std::size_t c = 2 * i + 1;
        if (c >= n) break;
        if (c + 1 < n && before(heap[c + 1].cost, heap[c + 1].hops, heap[c + 1].vertex, heap[c].cost, heap[c].hops,
                                heap[c].vertex)) {
          ++c;
        }
        if (!before(heap[c].cost, heap[c].hops, heap[c].vertex, last.cost, last.hops, last.vertex)) break;
        heap[i] = heap[c];
        i = c;
      }
      heap[i] = last;
    }
    return top;
  };

  stamp[source] = epoch;
  dist[source] = 0;
  hops[source] = 0;
  parent[source] = -1;
  time[source] = 0.0;
  push({0, 0, source});
  while (!heap.empty()) {
    const Item item = pop();
    const int u = item.vertex;
    if (done[u] == epoch) continue;
    if (item.cost != dist[u] || item.hops != hops[u]) continue;  // stale entry
    done[u] = epoch;
    ws.settled_.push_back(u);
    if (u == target) break;
    const int h = item.hops + 1;
    for (int m = offsets[u], end = offsets[u + 1]; m < end; ++m) {
      const int v = targets[m];
      if (done[v] == epoch) continue;
      const std::int64_t c = item.cost + costs.move_cost_q(m);
      if (stamp[v] == epoch && !(c < dist[v] || (c == dist[v] && h < hops[v]))) continue;
      stamp[v] = epoch;
      dist[v] = c;
      hops[v] = h;
      const int e = costs.best_edge(m);
      parent[v] = e;
      time[v] = time[u] + edges[e].time_s;
      push({c, h, v});
    }
  }
}

void shortest_path_tree(const LatticeGraph& graph, const EdgeCosts& costs, int source, SearchWorkspace& workspace) {
  if (source < 0 || source >= graph.num_vertices()) {
    throw std::invalid_argument("shortest_path_tree: source " + std::to_string(source) + " is not a vertex");
  }
  run_dijkstra(graph, costs, source, -1, workspace);
}

void describe_path(const ConstraintSet& constraints, const EdgeCosts& costs, const LatticeGraph& graph, Path& path) {
  path.time_s = 0.0;
  path.cost = 0.0;
  for (const int e : path.edges) {
    path.time_s += graph.edge(e).time_s;
    path.cost += costs.edge_cost(e);
  }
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
    throw std::invalid_argument("shortest_path: vertex " + std::to_string(source < 0 || source >= n ? source : target) +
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

std::optional<Path> shortest_path(const LatticeGraph& graph, const ConstraintSet& constraints, std::span<const double> w,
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
