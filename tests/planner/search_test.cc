// Tests of the Dijkstra search: path bookkeeping, phi, compliance of the initial specification,
// agreement with Bellman-Ford (in doubles, and in exact rationals with every optimal path counted),
// exact ties and the fewer-edges rule, the fixed point and its overflow check, determinism across
// threads.
#include "planner/search.h"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <thread>

#include "tests/planner/exact_oracle.h"
#include "tests/planner/test_worlds.h"
#include "worlds/errors.h"

using namespace aplnav;
using namespace aplnav::planner;
using namespace aplnav::planner::testing;
namespace exact = ::aplnav::testing::exact;

namespace {

struct Fixture {
  World world;
  LatticeGraph graph;
  RuleSet rules;
  ConstraintSet constraints;
};

Fixture tiny() {
  Fixture f;
  f.world = load_world(tiny_dir());
  f.graph = build_lattice_graph(f.world, {});
  f.rules = load_rules(tiny_dir() + "/rules.yaml");
  f.constraints = build_constraints(f.graph, f.rules);
  return f;
}

Weights random_weights(const ConstraintSet& set, std::mt19937_64& rng) {
  Weights w(set.size());
  for (int k = 0; k < set.size(); ++k) {
    const Constraint& c = set[k];
    // penalties mostly small so that paths vary, sometimes anywhere up to u
    const double hi = std::uniform_real_distribution<double>(0, 1)(rng) < 0.8 ? std::min(c.upper, 10.0) : c.upper;
    w[k] = c.kind == ConstraintKind::kPenalty ? std::uniform_real_distribution<double>(0, hi)(rng)
                                              : std::uniform_real_distribution<double>(c.lower, 0)(rng);
  }
  return w;
}

// Bellman-Ford on (cost, edges) with a relative tolerance on cost: the reference for Dijkstra.
struct Reference {
  std::vector<double> cost;
  std::vector<int> hops;
};
Reference bellman_ford(const LatticeGraph& g, const std::vector<double>& edge_cost, int source) {
  const double inf = std::numeric_limits<double>::infinity();
  Reference r{std::vector<double>(static_cast<std::size_t>(g.num_vertices()), inf),
              std::vector<int>(static_cast<std::size_t>(g.num_vertices()), 0)};
  r.cost[static_cast<std::size_t>(source)] = 0.0;
  for (int it = 0; it < g.num_vertices(); ++it) {
    bool changed = false;
    for (int e = 0; e < g.num_edges(); ++e) {
      const auto u = static_cast<std::size_t>(g.edge(e).from), v = static_cast<std::size_t>(g.edge(e).to);
      if (r.cost[u] == inf) continue;
      const double c = r.cost[u] + edge_cost[static_cast<std::size_t>(e)];
      const int h = r.hops[u] + 1;
      const double tol = 1e-9 * std::max(1.0, c);
      if (c < r.cost[v] - tol || (std::abs(c - r.cost[v]) <= tol && h < r.hops[v])) {
        r.cost[v] = c;
        r.hops[v] = h;
        changed = true;
      }
    }
    if (!changed) break;
  }
  return r;
}

}  // namespace

TEST_CASE("dijkstra: path time equals the sum of its edge times and cost equals t(P) + phi . w") {
  const Fixture f = tiny();
  std::mt19937_64 rng(1);
  SearchWorkspace ws;
  for (int trial = 0; trial < 20; ++trial) {
    const auto w = trial == 0 ? f.constraints.initial_weights() : random_weights(f.constraints, rng);
    for (const GraphTask& task : f.graph.tasks()) {
      const auto path = shortest_path(f.graph, f.constraints, w, task.source, task.target, ws);
      REQUIRE(path);
      REQUIRE(path->vertices.front() == task.source);
      REQUIRE(path->vertices.back() == task.target);
      REQUIRE(path->vertices.size() == path->edges.size() + 1);
      double t = 0.0;
      for (std::size_t i = 0; i < path->edges.size(); ++i) {
        const Edge& e = f.graph.edge(path->edges[i]);
        REQUIRE(e.from == path->vertices[i]);
        REQUIRE(e.to == path->vertices[i + 1]);
        t += e.time_s;
      }
      REQUIRE(path->time_s == Approx(t).epsilon(1e-12));
      double phi_w = 0.0;
      for (int k = 0; k < f.constraints.size(); ++k) phi_w += path->phi[static_cast<std::size_t>(k)] * w[static_cast<std::size_t>(k)];
      REQUIRE(path->cost == Approx(path->time_s + phi_w).epsilon(1e-9));
    }
  }
}

TEST_CASE("dijkstra: phi matches a brute-force recount, violations and roads follow from it") {
  const Fixture f = tiny();
  std::mt19937_64 rng(2);
  SearchWorkspace ws;
  for (int trial = 0; trial < 20; ++trial) {
    const auto w = random_weights(f.constraints, rng);
    for (const GraphTask& task : f.graph.tasks()) {
      const auto path = shortest_path(f.graph, f.constraints, w, task.source, task.target, ws);
      REQUIRE(path);
      for (int k = 0; k < f.constraints.size(); ++k) {
        const auto& edges = f.constraints[k].edges;
        int count = 0;
        for (const int e : path->edges) count += std::count(edges.begin(), edges.end(), e) > 0;
        REQUIRE(path->phi[static_cast<std::size_t>(k)] == count);
        const bool listed_v = std::count(path->violated.begin(), path->violated.end(), k) > 0;
        const bool listed_r = std::count(path->roads.begin(), path->roads.end(), k) > 0;
        const bool penalty = f.constraints[k].kind == ConstraintKind::kPenalty;
        REQUIRE(listed_v == (penalty && count > 0));
        REQUIRE(listed_r == (!penalty && count > 0));
      }
    }
  }
}

TEST_CASE("dijkstra: the initial-spec path violates no rule whenever a compliant path exists") {
  for (const std::string which : {"tiny", "facility"}) {
    Fixture f;
    f.world = load_world(which == "tiny" ? tiny_dir() : default_world_dir());
    f.graph = build_lattice_graph(f.world, {});
    f.rules = load_rules(which == "tiny" ? tiny_dir() + "/rules.yaml" : facility_rules("typical"));
    f.constraints = build_constraints(f.graph, f.rules);
    // edges in no penalty constraint
    std::vector<char> clean(static_cast<std::size_t>(f.graph.num_edges()), 1);
    for (const Constraint& c : f.constraints.constraints()) {
      if (c.kind == ConstraintKind::kPenalty) {
        for (const int e : c.edges) clean[static_cast<std::size_t>(e)] = 0;
      }
    }
    const auto w0 = f.constraints.initial_weights();
    SearchWorkspace ws;
    int compliant_tasks = 0;
    for (const GraphTask& task : f.graph.tasks()) {
      // breadth-first search over clean edges: does a compliant path exist?
      std::vector<char> seen(static_cast<std::size_t>(f.graph.num_vertices()), 0);
      std::vector<int> queue{task.source};
      seen[static_cast<std::size_t>(task.source)] = 1;
      for (std::size_t i = 0; i < queue.size(); ++i) {
        for (int e = 2 * f.graph.move_begin(queue[i]); e < 2 * f.graph.move_end(queue[i]); ++e) {
          const int v = f.graph.edge(e).to;
          if (clean[static_cast<std::size_t>(e)] && !seen[static_cast<std::size_t>(v)]) {
            seen[static_cast<std::size_t>(v)] = 1;
            queue.push_back(v);
          }
        }
      }
      const bool exists = seen[static_cast<std::size_t>(task.target)];
      const auto path = shortest_path(f.graph, f.constraints, w0, task.source, task.target, ws);
      REQUIRE(path);
      INFO(which << " task " << task.name);
      if (exists) REQUIRE(path->violated.empty());
      compliant_tasks += exists;
    }
    REQUIRE(compliant_tasks > 0);
  }
}

TEST_CASE("dijkstra: when every path breaks a rule the initial-spec path still exists and reports it") {
  World world = box_world(10.0, 4.0);
  add_endpoint(world, "w", Vec2(1.5, 1.5));
  add_endpoint(world, "e", Vec2(8.5, 1.5));
  add_all_tasks(world);
  const LatticeGraph g = build_lattice_graph(world, {});
  const ConstraintSet set =
      build_constraints(g, parse_rules("- {id: wall, type: avoid, polygon: [[4.8, 0], [5.2, 0], [5.2, 4], [4.8, 4]]}\n", "r"));
  SearchWorkspace ws;
  const auto path = shortest_path(g, set, set.initial_weights(), g.tasks()[0].source, g.tasks()[0].target, ws);
  REQUIRE(path);
  REQUIRE(path->violated == std::vector<int>{0});
  REQUIRE(path->phi[0] == 1);  // it crosses the zone on one edge only
}

TEST_CASE("dijkstra: agrees with Bellman-Ford on small random multigraphs, ties to fewer edges") {
  std::mt19937_64 rng(42);
  SearchWorkspace ws;
  for (int trial = 0; trial < 200; ++trial) {
    const int n = std::uniform_int_distribution<int>(2, 12)(rng);
    std::vector<Vec2> pos;
    for (int i = 0; i < n; ++i) pos.emplace_back(i, 0);
    std::vector<Edge> edges;
    // integer times make equal-cost paths with different edge counts common
    std::uniform_int_distribution<int> time(1, 4);
    for (int a = 0; a < n; ++a) {
      for (int b = 0; b < n; ++b) {
        if (a == b || std::uniform_real_distribution<double>(0, 1)(rng) > 0.35) continue;
        const double tf = time(rng), th = time(rng);
        edges.push_back({a, b, 1.0, 1.0, tf, Speed::kFull});
        edges.push_back({a, b, 1.0, 0.5, th, Speed::kSlow});
      }
    }
    const LatticeGraph g = make_graph(pos, edges);
    // per-edge weights: negative ones too, keeping every cost positive
    std::vector<double> edge_w(static_cast<std::size_t>(g.num_edges()));
    std::vector<double> cost(edge_w.size());
    for (int e = 0; e < g.num_edges(); ++e) {
      const double t = g.edge(e).time_s;
      const int pick = std::uniform_int_distribution<int>(0, 3)(rng);
      edge_w[static_cast<std::size_t>(e)] = pick == 0 ? 0.0 : pick == 1 ? -0.5 * t : pick == 2 ? 1.0 : 0.25;
      cost[static_cast<std::size_t>(e)] = t + edge_w[static_cast<std::size_t>(e)];
    }
    EdgeCosts costs;
    costs.assign_edge_weights(g, edge_w);
    const ConstraintSet none = make_constraints(g.num_edges(), {});
    for (int s = 0; s < n; ++s) {
      const Reference ref = bellman_ford(g, cost, s);
      for (int t = 0; t < n; ++t) {
        const auto path = shortest_path(g, none, costs, s, t, ws);
        INFO("trial " << trial << " " << s << "->" << t);
        if (!std::isfinite(ref.cost[static_cast<std::size_t>(t)])) {
          REQUIRE_FALSE(path);
          continue;
        }
        REQUIRE(path);
        REQUIRE(path->cost == Approx(ref.cost[static_cast<std::size_t>(t)]).epsilon(1e-9));
        REQUIRE(static_cast<int>(path->edges.size()) == ref.hops[static_cast<std::size_t>(t)]);
      }
    }
  }
}

namespace {

// The planner's exact cost in quanta as a rational number of seconds.
exact::Rational seconds(Quanta q) { return exact::Rational(exact::BigInt(to_string_quanta(q))) * exact::pow2(-60); }

// Checks a planner path against the exact reference: a chain from source to target, of the optimal
// exact cost and the fewest edges among optimal paths, with cost_q and time_q the exact sums.
void check_exact(const LatticeGraph& g, const std::vector<exact::Rational>& cost, const exact::Reference& ref,
                 const Path& path, int source, int target) {
  REQUIRE(path.vertices.front() == source);
  REQUIRE(path.vertices.back() == target);
  for (std::size_t i = 0; i < path.edges.size(); ++i) {
    REQUIRE(g.edge(path.edges[i]).from == path.vertices[i]);
    REQUIRE(g.edge(path.edges[i]).to == path.vertices[i + 1]);
  }
  const auto t = static_cast<std::size_t>(target);
  REQUIRE(exact::path_cost(cost, path.edges) == ref.cost[t]);
  REQUIRE(seconds(path.cost_q) == ref.cost[t]);
  REQUIRE(static_cast<int>(path.edges.size()) == ref.hops[t]);
  exact::Rational time = 0;
  for (const int e : path.edges) time += exact::planner_value(g.edge(e).time_s);
  REQUIRE(seconds(path.time_q) == time);
}

}  // namespace

TEST_CASE("dijkstra: on lattice-like multigraphs it matches an exact-rational Bellman-Ford, ties to fewer edges") {
  // edge lengths of the lattice's kinds and their doubles, at full and half speed, so that equal
  // costs with different edge counts are common (a half-speed edge costs two full-speed ones)
  std::mt19937_64 rng(7);
  SearchWorkspace ws;
  int tied = 0, fewer_edges_decided = 0;
  for (int trial = 0; trial < 150; ++trial) {
    const int n = std::uniform_int_distribution<int>(3, 10)(rng);
    const double spacing = std::vector<double>{1.0, 0.25, 0.3, 0.6}[static_cast<std::size_t>(trial % 4)];
    const double v = trial % 3 == 0 ? 0.8 : 1.0;
    std::vector<Vec2> pos;
    for (int i = 0; i < n; ++i) pos.emplace_back(i, 0);
    std::vector<Edge> edges;
    for (int a = 0; a < n; ++a) {
      for (int b = 0; b < n; ++b) {
        if (a == b || std::uniform_real_distribution<double>(0, 1)(rng) > 0.4) continue;
        const int kind = std::uniform_int_distribution<int>(0, 4)(rng);
        const double len = spacing * (kind == 0 ? 1.0 : kind == 1 ? std::hypot(1, 1) : kind == 2 ? std::hypot(1, 2)
                                                  : kind == 3 ? 2.0 : 2.0 * std::hypot(1, 1));
        edges.push_back({a, b, len, v, len / v, Speed::kFull});
        edges.push_back({a, b, len, 0.5 * v, len / (0.5 * v), Speed::kSlow});
      }
    }
    const LatticeGraph g = make_graph(pos, edges);
    // per-edge weights as constraints give them: none, a reward at its bound -(1 - eps) t, penalties
    std::vector<double> edge_w(static_cast<std::size_t>(g.num_edges()));
    for (int e = 0; e < g.num_edges(); ++e) {
      const double t = g.edge(e).time_s;
      const int pick = std::uniform_int_distribution<int>(0, 5)(rng);
      edge_w[static_cast<std::size_t>(e)] = pick <= 2 ? 0.0 : pick == 3 ? -(1.0 - 0.01) * t : pick == 4 ? spacing * std::hypot(1, 1) : 0.75;
    }
    EdgeCosts costs;
    costs.assign_edge_weights(g, edge_w);
    const std::vector<exact::Rational> cost = exact::edge_costs(g, edge_w);
    const ConstraintSet none = make_constraints(g.num_edges(), {});
    for (int s = 0; s < n; ++s) {
      const exact::Reference ref = exact::bellman_ford(g, cost, s);
      for (int t = 0; t < n; ++t) {
        INFO("trial " << trial << " " << s << "->" << t);
        const auto path = shortest_path(g, none, costs, s, t, ws);
        REQUIRE(path.has_value() == ref.reached[static_cast<std::size_t>(t)]);
        if (!path) continue;
        check_exact(g, cost, ref, *path, s, t);
        tied += ref.optimal_paths[static_cast<std::size_t>(t)] > 1.0;
      }
    }
    // the fewer-edges rule decided some query: a path of equal exact cost with more edges exists
    for (int s = 0; s < n; ++s) {
      const exact::Reference ref = exact::bellman_ford(g, cost, s);
      for (int e = 0; e < g.num_edges(); ++e) {
        const auto u = static_cast<std::size_t>(g.edge(e).from), w = static_cast<std::size_t>(g.edge(e).to);
        if (ref.reached[u] && ref.cost[u] + cost[static_cast<std::size_t>(e)] == ref.cost[w] &&
            ref.hops[u] + 1 > ref.hops[w]) {
          ++fewer_edges_decided;
        }
      }
    }
  }
  CHECK(tied > 50);
  CHECK(fewer_edges_decided > 10);
}

TEST_CASE("dijkstra: a half-speed diagonal ties two full-speed diagonals exactly and wins by fewer edges") {
  // at 1 ns the full diagonal sqrt(2) s rounds down and the half-speed one 2 sqrt(2) s up, so the two
  // full-speed edges would win by 1 ns: exact costs tie, and one edge beats two
  const double d = std::hypot(1.0, 1.0);
  std::vector<Edge> edges;
  for (const auto& [a, b] : {std::pair{0, 1}, std::pair{1, 2}}) {
    edges.push_back({a, b, d, 1.0, d / 1.0, Speed::kFull});
    edges.push_back({a, b, d, 0.5, d / 0.5, Speed::kSlow});
  }
  edges.push_back({0, 2, d, 1.0, 10.0, Speed::kFull});  // a slow full-speed edge, e.g. a penalty's
  edges.push_back({0, 2, d, 0.5, d / 0.5, Speed::kSlow});
  const LatticeGraph g = make_graph({{0, 0}, {1, 1}, {2, 2}}, edges);
  const ConstraintSet none = make_constraints(g.num_edges(), {});
  SearchWorkspace ws;
  const auto p = shortest_path(g, none, Weights(), 0, 2, ws);
  REQUIRE(p);
  REQUIRE(p->vertices == std::vector<int>{0, 2});
  REQUIRE(g.edge(p->edges[0]).speed == Speed::kSlow);
  REQUIRE(p->time_q == 2 * to_quanta(d));
  REQUIRE(p->time_s == 2 * d);
}

TEST_CASE("dijkstra: on the tiny lattice under random weights it matches the exact-rational Bellman-Ford") {
  const Fixture f = tiny();
  std::mt19937_64 rng(5);
  SearchWorkspace ws;
  for (int trial = 0; trial < 6; ++trial) {
    const Weights w = trial == 0 ? f.constraints.initial_weights() : trial == 1 ? f.constraints.base_weights()
                                                                                  : random_weights(f.constraints, rng);
    const EdgeCosts costs(f.graph, f.constraints, w);
    const std::vector<exact::Rational> cost = exact::edge_costs(f.graph, f.constraints, w);
    for (const int s : {f.graph.tasks()[0].source, f.graph.tasks().back().source}) {
      const exact::Reference ref = exact::bellman_ford(f.graph, cost, s);
      for (int t = 0; t < f.graph.num_vertices(); t += 3) {
        INFO("trial " << trial << " " << s << "->" << t);
        const auto path = shortest_path(f.graph, f.constraints, costs, s, t, ws);
        REQUIRE(path);
        check_exact(f.graph, cost, ref, *path, s, t);
      }
    }
  }
}

TEST_CASE("fixed point: doubles from 2^-8 s up are exact, smaller ones round to the quantum, bad ones are refused") {
  // exact: the value times 2^60 is the integer it stands for
  for (const double x : {1.0, std::sqrt(2.0), std::sqrt(5.0) * 0.06, 0.00390625, 171234.56789, -0.99 * 0.3, 1e15}) {
    REQUIRE(seconds(to_quanta(x)) == exact::exact(x));
    REQUIRE(to_seconds(to_quanta(x)) == x);
  }
  // rounded: to the nearest quantum, ties to even
  REQUIRE(to_quanta(0x1p-61) == 0);
  REQUIRE(to_quanta(0x3p-61) == 2);
  REQUIRE(to_quanta(0x1p-60) == 1);
  REQUIRE(to_quanta(-0x5p-62) == -1);
  REQUIRE(to_quanta(1e-300) == 0);
  REQUIRE(seconds(to_quanta(1e-9)) == exact::planner_value(1e-9));
  REQUIRE(to_string_quanta(to_quanta(-1.0)) == "-1152921504606846976");
  // refused
  REQUIRE_THROWS_WITH(to_quanta(std::nan(""), "edge time"), Catch::Contains("edge time") && Catch::Contains("not finite"));
  REQUIRE_THROWS_AS(to_quanta(HUGE_VAL), aplnav::InternalError);
  REQUIRE_THROWS_AS(to_quanta(0x1p62), aplnav::InternalError);
  // a weight so large that a path's cost could overflow the keys: the message gives the numbers
  const World world = load_world(default_world_dir());
  const LatticeGraph g = build_lattice_graph(world, {});
  const ConstraintSet set = build_constraints(g, load_rules(facility_rules("typical")));
  Weights w = set.initial_weights();
  REQUIRE_NOTHROW(EdgeCosts(g, set, w));
  w[0] = 1e15;
  REQUIRE_THROWS_WITH(EdgeCosts(g, set, w), Catch::Contains("exceeds what the search's 128-bit keys hold") &&
                                                Catch::Contains(std::to_string(g.num_vertices()) + " vertices"));
}

TEST_CASE("dijkstra: of two equal-cost paths the one with fewer edges wins, then the full-speed edge") {
  std::vector<Edge> edges;
  add_move_pair(edges, 0, 1, 1.0);
  add_move_pair(edges, 1, 2, 1.0);
  add_move_pair(edges, 0, 2, 2.0);
  const LatticeGraph g = make_graph({{0, 0}, {1, 0}, {2, 0}}, edges);
  const ConstraintSet none = make_constraints(g.num_edges(), {});
  SearchWorkspace ws;
  const auto direct = shortest_path(g, none, Weights(), 0, 2, ws);
  REQUIRE(direct);
  REQUIRE(direct->vertices == std::vector<int>{0, 2});
  REQUIRE(g.edge(direct->edges[0]).speed == Speed::kFull);
  // a weight that makes the two parallel edges of 0->2 cost the same: the full-speed one wins
  std::vector<double> edge_w(static_cast<std::size_t>(g.num_edges()), 0.0);
  for (int e = 0; e < g.num_edges(); ++e) {
    if (g.edge(e).from == 0 && g.edge(e).to == 2 && g.edge(e).speed == Speed::kFull) edge_w[static_cast<std::size_t>(e)] = 2.0;
  }
  EdgeCosts costs;
  costs.assign_edge_weights(g, edge_w);  // 0->2: full 2 + 2 = 4, half 4
  const auto p = shortest_path(g, none, costs, 0, 2, ws);
  REQUIRE(p->vertices == std::vector<int>{0, 1, 2});  // 2 < 4
  const auto q = shortest_path(g, none, costs, 2, 0, ws);
  REQUIRE(q->vertices == std::vector<int>{2, 0});
}

TEST_CASE("dijkstra: the same query gives the same path, serially and from two threads at once") {
  const World world = load_world(default_world_dir());
  const RuleSet rules = load_rules(facility_rules("large"));
  const LatticeGraph g = zone_graph(build_lattice_graph(world, {}), rules);
  const ConstraintSet set = build_constraints(g, rules);
  std::mt19937_64 rng(3);
  std::vector<Weights> ws_list;
  for (int i = 0; i < 6; ++i) ws_list.push_back(random_weights(set, rng));
  auto run_all = [&](std::vector<std::vector<int>>& out) {
    SearchWorkspace ws;
    for (const auto& w : ws_list) {
      for (std::size_t t = 0; t < g.tasks().size(); t += 7) {
        out.push_back(shortest_path(g, set, w, g.tasks()[t].source, g.tasks()[t].target, ws)->edges);
      }
    }
  };
  std::vector<std::vector<int>> serial, a, b;
  run_all(serial);
  std::thread ta([&] { run_all(a); });
  std::thread tb([&] { run_all(b); });
  ta.join();
  tb.join();
  REQUIRE(a == serial);
  REQUIRE(b == serial);
  // a shared EdgeCosts gives the same as the per-workspace one
  const EdgeCosts shared(g, set, ws_list[0]);
  SearchWorkspace ws;
  REQUIRE(shortest_path(g, set, shared, g.tasks()[0].source, g.tasks()[0].target, ws)->edges == serial[0]);
}

TEST_CASE("dijkstra: a path to itself has no edges and weights making a cost non-positive are rejected") {
  const Fixture f = tiny();
  SearchWorkspace ws;
  const auto self = shortest_path(f.graph, f.constraints, f.constraints.base_weights(), 3, 3, ws);
  REQUIRE(self);
  REQUIRE(self->edges.empty());
  REQUIRE(self->time_s == 0.0);
  auto w = f.constraints.base_weights();
  for (int k = 0; k < f.constraints.size(); ++k) {
    if (f.constraints[k].kind == ConstraintKind::kReward) w[static_cast<std::size_t>(k)] = -100.0;
  }
  REQUIRE_THROWS_AS(shortest_path(f.graph, f.constraints, w, 0, 1, ws), aplnav::InternalError);
  REQUIRE_THROWS_AS(shortest_path(f.graph, f.constraints, W({1.0}), 0, 1, ws), aplnav::InternalError);
  REQUIRE_THROWS_AS(shortest_path(f.graph, f.constraints, f.constraints.base_weights(), 0, f.graph.num_vertices(), ws),
                    aplnav::InternalError);
}

TEST_CASE("dijkstra: the shortest-path tree gives every vertex the path, duration and edge count of a single query") {
  const Fixture f = tiny();
  const EdgeCosts costs(f.graph, f.constraints, f.constraints.initial_weights());
  SearchWorkspace tree, single;
  shortest_path_tree(f.graph, costs, 0, tree);
  REQUIRE(static_cast<int>(tree.settled().size()) == f.graph.num_vertices());
  for (int v = 0; v < f.graph.num_vertices(); ++v) {
    const auto p = shortest_path(f.graph, f.constraints, costs, 0, v, single);
    REQUIRE(tree.reached(v));
    REQUIRE(tree.time_s(v) == Approx(p->time_s).epsilon(1e-12));
    REQUIRE(tree.hops(v) == static_cast<int>(p->edges.size()));
    // the tree's path is the one the single query returns, edge for edge (learners cache trees)
    std::vector<int> edges;
    for (int x = v; tree.parent_edge(x) >= 0; x = f.graph.edge(tree.parent_edge(x)).from) edges.push_back(tree.parent_edge(x));
    std::reverse(edges.begin(), edges.end());
    REQUIRE(edges == p->edges);
  }
}

TEST_CASE("waypoints: the path's points with the planned speed of each segment") {
  const Fixture f = tiny();
  SearchWorkspace ws;
  const GraphTask& task = f.graph.tasks()[0];
  const auto path = shortest_path(f.graph, f.constraints, f.constraints.initial_weights(), task.source, task.target, ws);
  const auto wps = waypoints(f.graph, *path);
  REQUIRE(wps.size() == path->vertices.size());
  for (std::size_t i = 0; i < wps.size(); ++i) {
    REQUIRE(wps[i].position_m == f.graph.position(path->vertices[i]));
    REQUIRE(wps[i].speed_mps == (i + 1 < wps.size() ? f.graph.edge(path->edges[i]).speed_mps : 0.0));
  }
  // the tiny rules' speed limit at the east dock makes some task drive at half speed
  bool half = false;
  for (const GraphTask& t : f.graph.tasks()) {
    const auto p = shortest_path(f.graph, f.constraints, f.constraints.initial_weights(), t.source, t.target, ws);
    for (const int e : p->edges) half = half || f.graph.edge(e).speed == Speed::kSlow;
  }
  REQUIRE(half);
}

TEST_CASE("dijkstra: on the facility the tree's paths equal single queries under random weights") {
  const World world = load_world(default_world_dir());
  const RuleSet rules = load_rules(facility_rules("large"));
  const LatticeGraph g = zone_graph(build_lattice_graph(world, {}), rules);
  const ConstraintSet set = build_constraints(g, rules);
  std::mt19937_64 rng(11);
  SearchWorkspace tree, single;
  for (int trial = 0; trial < 2; ++trial) {
    const EdgeCosts costs(g, set, random_weights(set, rng));
    const int source = trial * 1571;
    shortest_path_tree(g, costs, source, tree);
    for (int v = 0; v < g.num_vertices(); v += 37) {
      const auto p = shortest_path(g, set, costs, source, v, single);
      std::vector<int> edges;
      for (int x = v; tree.parent_edge(x) >= 0; x = g.edge(tree.parent_edge(x)).from) edges.push_back(tree.parent_edge(x));
      std::reverse(edges.begin(), edges.end());
      REQUIRE(edges == p->edges);
    }
  }
}
