// The problem description (planner/scenario.h): world, rules, lattice and eps in; the graph, the
// constraints and their warnings out, built once and shared by copies and by other rules.
#include "planner/scenario.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <sstream>

#include <catch2/catch.hpp>

#include "planner/constraints.h"
#include "planner/graph_export.h"
#include "tests/planner/test_worlds.h"
#include "tests/test_util.h"
#include "worlds/errors.h"

using namespace aplnav;
using namespace aplnav::planner;
using Catch::Matchers::Contains;

namespace {

ScenarioOptions tiny(const std::string& rules = "") {
  ScenarioOptions o;
  o.world = testing::tiny_dir();
  o.rules_path = rules;
  return o;
}

}  // namespace

TEST_CASE("scenario: the world's default rules, their text, and the graph and constraints of the options") {
  const Scenario s = Scenario::load(tiny());
  CHECK(s.world().name == "tiny");
  CHECK(s.world_path() == std::filesystem::absolute(testing::tiny_dir()).lexically_normal().string());
  CHECK(s.rules_path() == testing::tiny_dir() + "/rules.yaml");
  CHECK(s.rules_yaml() == test::read_file(testing::tiny_dir() + "/rules.yaml"));
  CHECK(s.rules().rules.size() == 4);
  CHECK(s.lattice().spacing_m == 1.0);
  CHECK(s.eps() == 0.01);
  // the same graph and constraints the builders give for these options
  const LatticeGraph g = build_lattice_graph(s.world(), {});
  const ConstraintSet c = build_constraints(g, s.rules());
  CHECK(s.graph().num_edges() == g.num_edges());
  REQUIRE(s.constraints().size() == c.size());
  for (int k = 0; k < c.size(); ++k) CHECK(s.constraints()[k].edges == c[k].edges);
  // the warnings are the graph's, then the constraints'
  std::vector<std::string> expected = s.graph().warnings();
  expected.insert(expected.end(), s.constraints().warnings().begin(), s.constraints().warnings().end());
  CHECK(s.warnings() == expected);
  // a rule inside the central block covers no edge: warned about, naming it
  const Scenario blocked =
      s.with_rules("rules:\n  - {id: inside, type: avoid, polygon: [[5.5, 3], [6.5, 3], [6.5, 5], [5.5, 5]]}\n", "b.yaml");
  REQUIRE_FALSE(blocked.warnings().empty());
  CHECK_THAT(blocked.warnings().back(), Contains("inside"));
}

TEST_CASE("scenario: lattice options and eps reach the graph and the bounds") {
  ScenarioOptions o = tiny();
  o.lattice.spacing_m = 0.5;
  o.lattice.connectivity = 8;
  o.eps = 0.2;
  const Scenario s = Scenario::load(o);
  CHECK(s.lattice().spacing_m == 0.5);
  CHECK(s.lattice().connectivity == 8);
  CHECK(s.eps() == 0.2);
  for (const Constraint& c : s.constraints().constraints()) {
    if (c.kind == ConstraintKind::kReward) CHECK(c.lower == Approx(-(1 - 0.2) * c.t_min_s));
  }
  o.eps = 1.5;
  CHECK_THROWS_WITH(Scenario::load(o), Contains("eps"));
  o.eps = 0.01;
  o.lattice.connectivity = 5;
  CHECK_THROWS_AS(Scenario::load(o), InputError);
}

TEST_CASE("scenario: 'none' means no rules, a world without default rules is warned about") {
  const Scenario none = Scenario::load(tiny("none"));
  CHECK(none.rules().rules.empty());
  CHECK(none.constraints().size() == 0);
  CHECK(none.rules_path().empty());
  CHECK(none.warnings().empty());

  // a copy of the tiny world without its rules.yaml
  test::TempDir dir;
  for (const char* f : {"world.yaml", "map.yaml", "map.pgm"}) {
    std::filesystem::copy_file(testing::tiny_dir() + "/" + f, dir.file(f));
  }
  ScenarioOptions o;
  o.world = dir.path().string();
  const Scenario bare = Scenario::load(o);
  CHECK(bare.rules().rules.empty());
  REQUIRE(bare.warnings().size() == 1);
  CHECK_THAT(bare.warnings()[0], Contains("no rules.yaml and no --rules"));
}

TEST_CASE("scenario: other rules share the world and the graph, rules given as text keep their name") {
  const Scenario base = Scenario::load(tiny("none"));
  const std::string text = "rules:\n  - {id: z, type: avoid, polygon: [[4, 6.5], [5.5, 6.5], [5, 7.5]]}\n";
  const Scenario mine = base.with_rules(text, "participant P1 rules");
  CHECK(&mine.graph() == &base.graph());
  CHECK(&mine.world() == &base.world());
  CHECK(mine.rules_path() == "participant P1 rules");
  CHECK(mine.rules_yaml() == text);
  CHECK(mine.constraints().size() == 1);
  CHECK(base.constraints().size() == 0);
  CHECK_THROWS_WITH(base.with_rules("rules:\n  - {id: z, type: wall, polygon: [[1, 1], [2, 1], [2, 2]]}\n", "P2"),
                    Contains("P2:2") && Contains("unknown type 'wall'"));
  CHECK_THROWS_WITH(base.with_rules("rules:\n  - {id: off, type: avoid, polygon: [[1, 1], [90, 1], [2, 2]]}\n", "P3"),
                    Contains("lies off the map"));
  ScenarioOptions text_options = tiny();
  text_options.rules_yaml = text;
  text_options.rules_path = "inline";
  CHECK(Scenario::load(text_options).rules().rules[0].id == "z");
}

TEST_CASE("scenario: a speed zone of another factor plans on a re-timed copy, the shared graph stays at half speed") {
  const Scenario base = Scenario::load(tiny("none"));
  const LatticeGraph& shared = base.graph();
  const std::string polygon = "polygon: [[9.5, 0.5], [11.5, 0.5], [11.5, 5.5], [9.5, 5.5]]";
  for (const double f : {0.3, 0.7}) {
    CAPTURE(f);
    const Scenario mine = base.with_rules(
        "rules:\n  - {id: dock_slow, type: speed_limit, factor: " + std::to_string(f) + ", " + polygon + "}\n", "P1");
    const LatticeGraph& g = mine.graph();
    REQUIRE(&g != &shared);
    REQUIRE(g.num_edges() == shared.num_edges());
    // the slow edges touching the zone at f v_max, every other edge as the shared graph has it
    const Polygon& zone = mine.rules().rules[0].polygon;
    int retimed = 0;
    for (int e = 0; e < g.num_edges(); ++e) {
      const Edge& edge = g.edge(e);
      const bool touches = zone.intersects_segment(g.position(edge.from), g.position(edge.to));
      const double speed = edge.speed == Speed::kFull ? 1.0 : touches ? f : 0.5;
      REQUIRE(edge.speed_mps == speed);
      REQUIRE(edge.time_s == edge.length_m / speed);
      REQUIRE(shared.edge(e).speed_mps == (edge.speed == Speed::kFull ? 1.0 : 0.5));
      retimed += touches && edge.speed == Speed::kSlow;
    }
    CHECK(retimed > 0);
    // u is the sum of the times the rules plan on
    REQUIRE(mine.constraints().size() == 1);
    CHECK(mine.constraints()[0].upper == g.total_time_s());
    CHECK((f < 0.5 ? g.total_time_s() > shared.total_time_s() : g.total_time_s() < shared.total_time_s()));
    // every task's initial path obeys the zone; the one to the dock drives through it at f v_max
    for (const GraphTask& t : g.tasks()) CHECK(mine.plan(mine.weights("initial"), t.source, t.target).violated.empty());
    const Scenario::Route r = mine.route(mine.weights("initial"), mine.point("west", "--from"), mine.point("east", "--to"));
    CHECK(std::count(r.speed_mps.begin(), r.speed_mps.end(), f) >= 2);
    // other rules from this scenario go back to the shared graph
    CHECK(&mine.with_rules("rules: []\n", "P2").graph() == &shared);
  }
  // a zone of factor 0.5 keeps the shared graph
  const Scenario half =
      base.with_rules("rules:\n  - {id: dock_slow, type: speed_limit, factor: 0.5, " + polygon + "}\n", "P3");
  CHECK(&half.graph() == &shared);
}

TEST_CASE("scenario: with the paper's one half the facility's graph and constraints are byte-identical to before zone factors") {
  // the embedded facility without rules, and its typical rules (all speed zones at 0.5) as a participant's
  ScenarioOptions o;
  o.rules_path = "none";
  const Scenario base = Scenario::load(o);
  const std::string path = "worlds/facility/rules/typical.yaml";
  const Scenario typical = base.with_rules(test::read_file(std::string(APLNAV_SOURCE_DIR) + "/" + path), path);
  // the shared graph itself, every slow edge at half speed
  CHECK(&typical.graph() == &base.graph());
  for (int m = 0; m < typical.graph().num_moves(); ++m) REQUIRE(typical.graph().edge(2 * m + 1).speed_mps == 0.5);
  // `aplnav graph export --rules worlds/facility/rules/typical.yaml` (every edge's time, speed and
  // constraints, every constraint's bounds and size, the tasks), as the tree before speed zones had
  // their own factors wrote it: its length and FNV-1a 64-bit hash
  std::ostringstream out;
  write_graph_json(typical, out);
  const std::string text = out.str();
  std::uint64_t hash = 0xcbf29ce484222325ULL;
  for (const char c : text) hash = (hash ^ static_cast<unsigned char>(c)) * 0x100000001b3ULL;
  CHECK(text.size() == 10148213);
  CHECK(hash == 0x43a5280834f730a5ULL);
}

TEST_CASE("scenario: endpoints, weights and plans go through the scenario's graph and constraints") {
  const Scenario s = Scenario::load(tiny());
  const int west = s.vertex("west", "--from");
  const int east = s.vertex("east", "--to");
  CHECK(west != east);
  CHECK_THROWS_WITH(s.vertex("nowhere", "--from"), Contains("--from nowhere") && Contains("areas: "));
  const Weights w = s.weights("initial");
  CHECK(w == s.constraints().initial_weights());
  const Path p = s.plan(w, west, east);
  CHECK(p.vertices.front() == west);
  CHECK(p.vertices.back() == east);
  SearchWorkspace ws;
  CHECK(s.plan(s.weights("base"), west, east, ws).time_s <= p.time_s);
}

TEST_CASE("scenario: bad worlds and rules files are input errors naming the file") {
  ScenarioOptions o;
  o.world = "/nonexistent/world";
  CHECK_THROWS_WITH(Scenario::load(o), Contains("/nonexistent/world"));
  CHECK_THROWS_WITH(Scenario::load(tiny("/nonexistent/rules.yaml")), Contains("/nonexistent/rules.yaml"));
}

TEST_CASE("scenario: a point endpoint is the point itself, an area its vertex, a route runs point to point") {
  const Scenario s = Scenario::load(tiny());
  CHECK(s.point("1.5,2.25", "--from") == Vec2(1.5, 2.25));
  CHECK(s.point("west", "--from") == s.graph().position(s.vertex("west", "--from")));
  CHECK_THROWS_WITH(s.point("1.5,x", "--from"), Contains("--from 1.5,x") && Contains("a point x,y"));
  CHECK_THROWS_WITH(s.point("1,2,3", "--to"), Contains("--to 1,2,3"));

  const Vec2 from = s.point("west", "--from") + Vec2(0.2, 0.1);
  const Vec2 to = s.point("east", "--to") + Vec2(-0.1, 0.2);
  const Scenario::Route r = s.route(s.weights("initial"), from, to);
  const Path p = s.plan(s.weights("initial"), s.graph().nearest_vertex(from), s.graph().nearest_vertex(to));
  REQUIRE(r.points.size() == p.vertices.size() + 2);
  REQUIRE(r.speed_mps.size() == r.points.size());
  CHECK(r.points.front() == from);
  CHECK(r.points.back() == to);
  CHECK(r.points[1] == s.graph().position(p.vertices.front()));
  // the legs at the first and the last edge's speed, the path's edges at theirs, nothing after the goal
  CHECK(r.speed_mps.front() == s.graph().edge(p.edges.front()).speed_mps);
  for (std::size_t i = 0; i < p.edges.size(); ++i) CHECK(r.speed_mps[i + 1] == s.graph().edge(p.edges[i]).speed_mps);
  CHECK(r.speed_mps[r.speed_mps.size() - 2] == s.graph().edge(p.edges.back()).speed_mps);
  CHECK(r.speed_mps.back() == 0);
}

TEST_CASE("scenario: endpoints report where they snap, and points off the map, in obstacles or far from the lattice are refused") {
  const Scenario s = Scenario::load(tiny());
  const World& w = s.world();
  // an area: its point of interest and its vertex
  const Scenario::Endpoint west = s.endpoint("west", "--from");
  CHECK(west.area == "west");
  CHECK(west.requested == w.areas[static_cast<std::size_t>(w.find_area("west"))].poi);
  CHECK(west.snapped == s.graph().position(west.vertex));
  CHECK(west.snap_m == Approx((west.snapped - west.requested).norm()));
  // a free point: the nearest vertex and the distance to it
  const Vec2 p = west.snapped + Vec2(0.2, 0.1);
  char spec[64];
  std::snprintf(spec, sizeof spec, "%.17g,%.17g", p.x(), p.y());
  const Scenario::Endpoint e = s.endpoint(spec, "--from");
  CHECK(e.area.empty());
  CHECK(e.requested == p);
  CHECK(e.vertex == s.graph().nearest_vertex(p));
  CHECK(e.snap_m == Approx((s.graph().position(e.vertex) - p).norm()));
  // beyond the scenario's snap tolerance: one that the areas' points of interest keep, a point midway
  // between four lattice points (0.707 m from each) does not
  double farthest_poi = 0.0;
  for (const std::string area : {"west", "east", "north"}) farthest_poi = std::max(farthest_poi, s.endpoint(area, "--to").snap_m);
  REQUIRE(farthest_poi < 0.7);
  ScenarioOptions tight = tiny();
  tight.lattice.snap_tolerance_m = 0.5 * (farthest_poi + std::sqrt(0.5));
  const Scenario t = Scenario::load(tight);
  const Vec2 mid = west.snapped + Vec2(0.5, 0.5);
  REQUIRE(w.traversable(mid));
  std::snprintf(spec, sizeof spec, "%.17g,%.17g", mid.x(), mid.y());
  CHECK_NOTHROW(s.endpoint(spec, "--from"));
  CHECK_THROWS_WITH(t.endpoint(spec, "--from"),
                    Contains("--from") && Contains("farther than the snap tolerance") && Contains("--snap-tolerance"));
  std::snprintf(spec, sizeof spec, "%.17g,%.17g", p.x(), p.y());
  // not numbers, off the map, in an obstacle
  CHECK_THROWS_WITH(s.endpoint("nan,nan", "--from"), Contains("--from nan,nan") && Contains("two finite numbers"));
  CHECK_THROWS_WITH(s.endpoint("3,4abc", "--to"), Contains("--to 3,4abc") && Contains("two finite numbers"));
  CHECK_THROWS_WITH(s.endpoint("-5,-5", "--to"), Contains("--to -5,-5: the point lies off the map"));
  int ox = -1, oy = -1;
  for (int iy = 0; iy < w.grid.height() && ox < 0; ++iy) {
    for (int ix = 0; ix < w.grid.width() && ox < 0; ++ix) {
      if (w.grid.at(ix, iy) == 100) ox = ix, oy = iy;
    }
  }
  REQUIRE(ox >= 0);
  const Vec2 q = w.grid.cell_center(ox, oy);
  std::snprintf(spec, sizeof spec, "%.17g,%.17g", q.x(), q.y());
  CHECK_THROWS_WITH(s.endpoint(spec, "--from"), Contains("in an obstacle cell (occupied)") && Contains("free space"));
  CHECK_THROWS_WITH(s.point(spec, "--from"), Contains("in an obstacle cell (occupied)"));
  // a start whose footprint reaches into an obstacle: the cell next to one, with a robot radius of 3 cells
  const Vec2 beside = q + Vec2(1.5 * w.grid.resolution(), 0.0);
  if (w.traversable(beside)) {
    std::snprintf(spec, sizeof spec, "%.17g,%.17g", beside.x(), beside.y());
    CHECK_NOTHROW(s.point(spec, "--from"));
    CHECK_THROWS_WITH(s.point(spec, "--from", 3 * w.grid.resolution()), Contains("the robot's footprint"));
  }
}

TEST_CASE("scenario: a lattice too fine for the map is refused with the numbers before anything is built") {
  ScenarioOptions o;
  o.world = testing::tiny_dir();
  o.lattice.spacing_m = 0.001;
  CHECK_THROWS_WITH(Scenario::load(o), Contains("lattice spacing 0.001 m") && Contains("lattice points") &&
                                           Contains("more than the 2000000") && Contains("use --lattice"));
}
