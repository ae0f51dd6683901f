#include "deploy/route_graph.h"

#include <cstdint>
#include <fstream>
#include <limits>
#include <map>
#include <queue>
#include <random>
#include <set>

#include <catch2/catch.hpp>

#include "tests/deploy/deploy_test_util.h"
#include "planner/search.h"
#include "tests/test_util.h"

using namespace aplnav;
using namespace aplnav::deploy;

namespace {

// A route graph as a reader of the file sees it.
struct ParsedGraph {
  std::map<int, int> node_index;  // node id -> index
  struct Arc {
    int to;
    double cost;
  };
  std::vector<std::vector<Arc>> out;
};

// Checks what nav2_route's GeoJSON loader requires and reads the graph.
ParsedGraph parse_and_check(const nlohmann::json& j) {
  ParsedGraph g;
  REQUIRE(j.at("type") == "FeatureCollection");
  std::set<int> edge_ids;
  std::vector<const nlohmann::json*> edges;
  for (const auto& f : j.at("features")) {
    REQUIRE(f.at("type") == "Feature");
    const std::string geometry = f.at("geometry").at("type");
    const auto& p = f.at("properties");
    if (geometry == "Point") {
      REQUIRE(p.at("id").is_number_integer());
      CHECK(p.at("frame") == "map");
      REQUIRE(f.at("geometry").at("coordinates").size() == 2);
      const bool fresh = g.node_index.emplace(p.at("id").get<int>(), static_cast<int>(g.node_index.size())).second;
      REQUIRE(fresh);  // unique node ids
    } else {
      REQUIRE((geometry == "LineString" || geometry == "MultiLineString"));
      edges.push_back(&f);
    }
  }
  REQUIRE(!g.node_index.empty());
  REQUIRE(!edges.empty());
  g.out.resize(g.node_index.size());
  for (const auto* f : edges) {
    const auto& p = f->at("properties");
    const int id = p.at("id");
    REQUIRE(edge_ids.insert(id).second);       // unique edge ids
    REQUIRE(g.node_index.count(id) == 0);      // and none a node's
    const auto from = g.node_index.find(p.at("startid").get<int>());
    const auto to = g.node_index.find(p.at("endid").get<int>());
    REQUIRE(from != g.node_index.end());       // edges reference existing nodes
    REQUIRE(to != g.node_index.end());
    const double cost = p.at("cost");
    REQUIRE(cost > 0.0);
    REQUIRE(p.at("overridable") == false);
    const auto& limit = p.at("metadata").at("speed_limit");
    REQUIRE(limit.is_number_float());          // the AdjustSpeedLimit operation reads a float
    REQUIRE((limit.get<double>() == 100.0 || limit.get<double>() == 50.0));
    g.out[static_cast<std::size_t>(from->second)].push_back({to->second, cost});
  }
  return g;
}

// Dijkstra over the parsed graph from `source` on the file's costs, summed in doubles along the paths.
void dijkstra(const ParsedGraph& g, int source, std::vector<double>& costs) {
  const std::size_t n = g.out.size();
  costs.assign(n, std::numeric_limits<double>::infinity());
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
  costs[static_cast<std::size_t>(source)] = 0.0;
  heap.push({0.0, source});
  while (!heap.empty()) {
    const auto [d, u] = heap.top();
    heap.pop();
    if (d != costs[static_cast<std::size_t>(u)]) continue;
    for (const auto& a : g.out[static_cast<std::size_t>(u)]) {
      if (d + a.cost < costs[static_cast<std::size_t>(a.to)]) {
        costs[static_cast<std::size_t>(a.to)] = d + a.cost;
        heap.push({d + a.cost, a.to});
      }
    }
  }
}

}  // namespace

TEST_CASE("route graph: on every facility task the exported graph's shortest route costs what plan reports",
          "[deploy]") {
  const planner::Scenario s = testing::facility_scenario();
  const planner::ConstraintSet& c = s.constraints();
  // initial, base and a weight vector drawn inside the bounds
  std::mt19937_64 rng(14);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  planner::Weights drawn = c.lower_bounds();
  for (int k = 0; k < c.size(); ++k) drawn[k] += unit(rng) * unit(rng) * (c[k].upper - c[k].lower) * 0.01;
  const std::vector<std::pair<const char*, planner::Weights>> specs = {
      {"initial", c.initial_weights()}, {"base", c.base_weights()}, {"drawn", drawn}};

  for (const auto& [name, w] : specs) {
    INFO("weights " << name);
    // through the file, as a reader gets it
    test::TempDir dir;
    write_route_graph(s, w, dir.file("graph.geojson"));
    std::ifstream in(dir.file("graph.geojson"));
    const ParsedGraph g = parse_and_check(nlohmann::json::parse(in));
    REQUIRE(static_cast<int>(g.node_index.size()) == s.graph().num_vertices());

    std::map<int, std::vector<double>> trees;
    REQUIRE(s.graph().tasks().size() == 72);
    for (const planner::GraphTask& t : s.graph().tasks()) {
      INFO("task " << t.name);
      auto& tree = trees[t.source];
      if (tree.empty()) dijkstra(g, g.node_index.at(t.source), tree);
      const planner::Path path = s.plan(w, t.source, t.target);
      // the file's edge costs are the planner's exact ones rounded to doubles, so a reader's optimal
      // route costs what plan reports within the rounding of a double sum
      const int target = g.node_index.at(t.target);
      CHECK(std::abs(tree[static_cast<std::size_t>(target)] - path.cost) <= 1e-12 * path.cost * static_cast<double>(path.edges.size() + 1));
    }
  }
}

TEST_CASE("route graph: one edge per move, the cheaper parallel edge's cost and speed", "[deploy]") {
  const planner::Scenario s = testing::tiny_scenario();
  const planner::Weights w = s.constraints().initial_weights();
  const nlohmann::ordered_json j = route_graph_geojson(s, w);
  const planner::EdgeCosts costs(s.graph(), s.constraints(), w);
  int edges = 0, slow = 0;
  std::set<std::string> areas;
  for (const auto& f : j.at("features")) {
    const auto& p = f.at("properties");
    if (f.at("geometry").at("type") == "Point") {
      if (p.contains("metadata")) {
        for (const auto& a : p.at("metadata").at("areas")) areas.insert(a.get<std::string>());
      }
      continue;
    }
    const int m = p.at("id").get<int>() - s.graph().num_vertices();
    const int e = costs.best_edge(m);
    CHECK(p.at("startid") == s.graph().edge(e).from);
    CHECK(p.at("endid") == s.graph().edge(e).to);
    CHECK(p.at("cost").get<double>() == costs.edge_cost(e));
    CHECK(p.at("metadata").at("speed_limit").get<double>() == 100.0 * s.graph().edge(e).speed_mps / s.lattice().v_max_mps);
    slow += e % 2 == 1;
    ++edges;
  }
  CHECK(edges == s.graph().num_moves());
  CHECK(slow > 0);  // in the speed zone at its penalty, the half-speed edges are the cheaper ones
  CHECK(areas == std::set<std::string>{"west", "east", "north"});
}
