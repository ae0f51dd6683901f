#include "deploy/rmf_graph.h"

#include <array>
#include <cmath>
#include <map>
#include <set>

#include <catch2/catch.hpp>
#include <yaml-cpp/yaml.h>

#include "tests/deploy/deploy_test_util.h"
#include "tests/test_util.h"
#include "worlds/errors.h"

using namespace aplnav;
using namespace aplnav::deploy;
using Catch::Matchers::Contains;

namespace {

struct Lane {
  Vec2 from, to;
  double speed_limit;
};

// Reads the nav graph with yaml-cpp as rmf_fleet_adapter's parse_graph does, checking every lane's
// vertices exist and every name is unique.
std::vector<Lane> parse_lanes(const std::string& path, const std::string& level, std::map<std::string, Vec2>& names) {
  const YAML::Node root = YAML::LoadFile(path);
  REQUIRE(root["building_name"]);
  REQUIRE(root["levels"].IsMap());
  const YAML::Node l = root["levels"][level];
  REQUIRE(l);
  std::vector<Vec2> vertices;
  for (const auto& v : l["vertices"]) {
    const Vec2 p(v[0].as<double>(), v[1].as<double>());
    const std::string name = v[2]["name"].as<std::string>();
    if (!name.empty()) REQUIRE(names.emplace(name, p).second);
    vertices.push_back(p);
  }
  std::vector<Lane> lanes;
  for (const auto& lane : l["lanes"]) {
    const auto a = lane[0].as<std::size_t>(), b = lane[1].as<std::size_t>();
    REQUIRE(a < vertices.size());
    REQUIRE(b < vertices.size());
    REQUIRE(a != b);
    lanes.push_back({vertices[a], vertices[b], lane[2]["speed_limit"].as<double>()});
  }
  return lanes;
}

double heading_deg(const Lane& l) {
  const Vec2 d = l.to - l.from;
  return std::atan2(d.y(), d.x()) * 180.0 / M_PI;
}

}  // namespace

TEST_CASE("rmf graph: the tiny world's initial specification as lanes", "[deploy]") {
  const planner::Scenario s = testing::tiny_scenario();
  test::TempDir dir;
  const RmfGraph g = write_rmf_nav_graph(s, s.constraints().initial_weights(), {}, dir.file("nav_graph.yaml"));
  std::map<std::string, Vec2> names;
  const std::vector<Lane> lanes = parse_lanes(dir.file("nav_graph.yaml"), "L1", names);
  REQUIRE(static_cast<int>(lanes.size()) == g.lanes);
  CHECK(g.dropped_moves > 0);
  CHECK(g.lanes + g.dropped_moves == s.graph().num_moves());
  CHECK(g.unreachable.empty());

  // the task endpoints are named where their areas snap
  REQUIRE(names.size() == 3);
  for (const char* area : {"west", "east", "north"}) {
    REQUIRE(names.count(area));
    CHECK(names[area] == s.graph().position(s.graph().area_vertex(s.graph().find_area(area))));
  }

  const Rule& south = s.rules().rules[static_cast<std::size_t>(s.rules().find("south_road"))];
  const Rule& north = s.rules().rules[static_cast<std::size_t>(s.rules().find("north_road"))];
  const Rule& avoid = s.rules().rules[static_cast<std::size_t>(s.rules().find("walkway_avoid"))];
  const Rule& dock = s.rules().rules[static_cast<std::size_t>(s.rules().find("dock_slow"))];
  int east_on_south = 0, on_north_upper = 0, on_north_lower = 0, slowed = 0;
  for (const Lane& l : lanes) {
    const Vec2 mid = 0.5 * (l.from + l.to);
    const double h = heading_deg(l);
    // no lane through the avoid zone
    CHECK_FALSE(avoid.polygon.intersects_segment(l.from, l.to));
    // the one-way road eastbound: no lane inside it heading within 45 degrees of west
    if (south.polygon.contains(mid)) {
      CHECK_FALSE(std::abs(std::abs(h) - 180.0) < 45.0);
      east_on_south += std::abs(h) < 45.0;
    }
    // the two-way road along +x: its lower half eastbound, its upper half westbound (right-hand traffic)
    if (north.polygon.contains(mid) && mid.y() > 6.5 + 1e-9) {
      CHECK_FALSE(std::abs(h) < 45.0);
      ++on_north_upper;
    }
    if (north.polygon.contains(mid) && mid.y() < 6.5 - 1e-9) {
      CHECK_FALSE(std::abs(std::abs(h) - 180.0) < 45.0);
      ++on_north_lower;
    }
    // half speed wherever a lane touches the speed zone, full speed elsewhere
    const bool in_dock = dock.polygon.intersects_segment(l.from, l.to);
    CHECK(l.speed_limit == (in_dock ? 0.5 : 1.0) * s.lattice().v_max_mps);
    slowed += in_dock;
  }
  CHECK(east_on_south > 0);
  CHECK(on_north_upper > 0);
  CHECK(on_north_lower > 0);
  CHECK(slowed == g.slowed_lanes);
  CHECK(slowed > 0);
}

TEST_CASE("rmf graph: base weights keep every move as a lane at full speed", "[deploy]") {
  const planner::Scenario s = testing::tiny_scenario();
  const RmfGraph g = rmf_nav_graph(s, s.constraints().base_weights());
  CHECK(g.lanes == s.graph().num_moves());
  CHECK(g.vertices == s.graph().num_vertices());
  CHECK(g.dropped_moves == 0);
  CHECK(g.slowed_lanes == 0);
  const YAML::Node root = YAML::Load(g.yaml);
  CHECK(root["levels"]["L1"]["lanes"].size() == static_cast<std::size_t>(s.graph().num_moves()));
}

TEST_CASE("rmf graph: a bad level name is refused naming the flag", "[deploy]") {
  const planner::Scenario s = testing::tiny_scenario();
  RmfOptions o;
  o.level = "level one";
  REQUIRE_THROWS_WITH(rmf_nav_graph(s, s.constraints().initial_weights(), o), Contains("--level"));
}

TEST_CASE("rmf graph: the facility's endpoints stay connected at its initial weights", "[deploy]") {
  const planner::Scenario s = testing::facility_scenario();
  const RmfGraph g = rmf_nav_graph(s, s.constraints().initial_weights());
  CHECK(g.unreachable.empty());
  CHECK(g.warnings.empty());
  std::set<std::string> names;
  const YAML::Node root = YAML::Load(g.yaml);
  CHECK(root["building_name"].as<std::string>() == "facility");
  for (const auto& v : root["levels"]["L1"]["vertices"]) {
    const std::string n = v[2]["name"].as<std::string>();
    if (!n.empty()) CHECK(names.insert(n).second);
  }
  CHECK(names.size() == 9);
}

TEST_CASE("rmf graph: a lane in speed zones of any factor runs at the planner's slow edge speed", "[deploy]") {
  planner::ScenarioOptions o;
  o.world = testing::source_path("worlds/tiny");
  o.rules_path = "none";
  // at the east dock a 0.3 zone, overlapped to the north by a 0.7 zone that reaches further west
  const planner::Scenario s = planner::Scenario::load(o).with_rules(
      "rules:\n"
      "  - {id: slow, type: speed_limit, factor: 0.3, polygon: [[9.5, 0.5], [11.5, 0.5], [11.5, 3.5], [9.5, 3.5]]}\n"
      "  - {id: brisk, type: speed_limit, factor: 0.7, polygon: [[8.8, 2.5], [11.5, 2.5], [11.5, 5.5], [8.8, 5.5]]}\n",
      "zones");
  test::TempDir dir;
  write_rmf_nav_graph(s, s.constraints().initial_weights(), {}, dir.file("nav.yaml"));
  std::map<std::string, Vec2> names;
  const std::vector<Lane> lanes = parse_lanes(dir.file("nav.yaml"), "L1", names);
  // the slow edge's speed of every move, by its end points (the file's coordinates read back exactly)
  const planner::LatticeGraph& g = s.graph();
  std::map<std::array<double, 4>, double> slow;
  for (int m = 0; m < g.num_moves(); ++m) {
    const Vec2 a = g.position(g.edge(2 * m).from), b = g.position(g.edge(2 * m).to);
    bool touches = false;
    for (const Rule& r : s.rules().rules) touches = touches || r.polygon.intersects_segment(a, b);
    slow[{a.x(), a.y(), b.x(), b.y()}] = touches ? g.edge(2 * m + 1).speed_mps : g.options().v_max_mps;
  }
  int at_03 = 0, at_07 = 0;
  for (const Lane& l : lanes) {
    const auto it = slow.find({l.from.x(), l.from.y(), l.to.x(), l.to.y()});
    REQUIRE(it != slow.end());
    CHECK(l.speed_limit == it->second);
    at_03 += l.speed_limit == 0.3;
    at_07 += l.speed_limit == 0.7;
  }
  CHECK(lanes.size() == slow.size());
  CHECK(at_03 > 0);
  CHECK(at_07 > 0);
}
