// Tests of the lattice multigraph: clearance, moves, parallel edges, components, snapping.
#include "planner/lattice_graph.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <set>

#include "tests/planner/test_worlds.h"
#include "worlds/errors.h"

using namespace aplnav;
using namespace aplnav::planner;
using namespace aplnav::planner::testing;
using Catch::Matchers::Contains;

namespace {

// Every field equal, the doubles bit for bit.
bool same_edge(const Edge& a, const Edge& b) {
  return a.from == b.from && a.to == b.to && a.length_m == b.length_m && a.speed_mps == b.speed_mps &&
         a.time_s == b.time_s && a.speed == b.speed;
}

// Brute force: true if every grid cell whose square comes closer than r to p is traversable.
bool brute_clear(const World& world, const Vec2& p, double r) {
  const OccupancyGrid& g = world.grid;
  for (int iy = 0; iy < g.height(); ++iy) {
    for (int ix = 0; ix < g.width(); ++ix) {
      if (world.traversable(ix, iy)) continue;
      const double x0 = ix * g.resolution(), y0 = iy * g.resolution();
      const double dx = std::max({x0 - p.x(), 0.0, p.x() - x0 - g.resolution()});
      const double dy = std::max({y0 - p.y(), 0.0, p.y() - y0 - g.resolution()});
      if (dx * dx + dy * dy < r * r - 1e-12) return false;
    }
  }
  return true;
}

}  // namespace

TEST_CASE("lattice graph: every vertex and sampled edge point keeps the robot's clearance") {
  World world = box_world(8.0, 6.0, {{3.0, 2.0, 4.0, 4.2}});
  const LatticeGraph g = build_lattice_graph(world, {});
  REQUIRE(g.num_vertices() > 20);
  for (int v = 0; v < g.num_vertices(); ++v) REQUIRE(brute_clear(world, g.position(v), 0.3));
  for (int e = 0; e < g.num_edges(); e += 2) {
    const Vec2 a = g.position(g.edge(e).from), b = g.position(g.edge(e).to);
    for (int i = 0; i <= 20; ++i) REQUIRE(brute_clear(world, a + (b - a) * (i / 20.0), 0.3 - 0.005));
  }
}

TEST_CASE("lattice graph: lattice points with clearance in open space are all vertices") {
  World world = box_world(8.0, 6.0);
  const LatticeGraph g = build_lattice_graph(world, {});
  // points at 0.5 + k; the wall is 0.1 m thick, so only the points at 0.5 from it ... all keep 0.3 m
  REQUIRE(g.num_vertices() == 8 * 6);
  REQUIRE(g.position(0).isApprox(Vec2(0.5, 0.5)));
  REQUIRE(g.position(1).isApprox(Vec2(1.5, 0.5)));  // row-major: x first
  REQUIRE(g.position(8).isApprox(Vec2(0.5, 1.5)));
}

TEST_CASE("lattice graph: moves come as full-speed and half-speed edge pairs with t = length / speed") {
  World world = box_world(6.0, 5.0);
  LatticeOptions opt;
  opt.v_max_mps = 1.5;
  const LatticeGraph g = build_lattice_graph(world, opt);
  REQUIRE(g.num_edges() == 2 * g.num_moves());
  double total = 0.0;
  for (int m = 0; m < g.num_moves(); ++m) {
    const Edge& full = g.edge(2 * m);
    const Edge& half = g.edge(2 * m + 1);
    REQUIRE(full.speed == Speed::kFull);
    REQUIRE(half.speed == Speed::kSlow);
    REQUIRE(full.from == half.from);
    REQUIRE(full.to == half.to);
    REQUIRE(g.move_target(m) == full.to);
    REQUIRE(full.speed_mps == 1.5);
    REQUIRE(half.speed_mps == 0.75);
    REQUIRE(full.length_m == Approx((g.position(full.to) - g.position(full.from)).norm()));
    REQUIRE(full.time_s == Approx(full.length_m / 1.5));
    REQUIRE(half.time_s == Approx(half.length_m / 0.75));
    total += full.time_s + half.time_s;
  }
  REQUIRE(g.total_time_s() == Approx(total));
  for (int v = 0; v < g.num_vertices(); ++v) {
    for (int m = g.move_begin(v); m < g.move_end(v); ++m) REQUIRE(g.edge(2 * m).from == v);
  }
}

TEST_CASE("lattice graph: interior vertices in open space have 16 or 8 neighbours") {
  World world = box_world(9.0, 9.0);
  for (int conn : {8, 16}) {
    LatticeOptions opt;
    opt.connectivity = conn;
    const LatticeGraph g = build_lattice_graph(world, opt);
    const int centre = g.nearest_vertex(Vec2(4.5, 4.5));
    REQUIRE(g.move_end(centre) - g.move_begin(centre) == conn);
    std::set<int> targets;
    for (int m = g.move_begin(centre); m < g.move_end(centre); ++m) targets.insert(g.move_target(m));
    REQUIRE(static_cast<int>(targets.size()) == conn);
    // a corner vertex: 3 neighbours with 8-connectivity, 5 with 16
    REQUIRE(g.move_end(0) - g.move_begin(0) == (conn == 8 ? 3 : 5));
  }
}

TEST_CASE("lattice graph: every move has its reverse") {
  World world = box_world(8.0, 6.0, {{2.0, 1.0, 2.6, 4.0}});
  const LatticeGraph g = build_lattice_graph(world, {});
  std::set<std::pair<int, int>> moves;
  for (int m = 0; m < g.num_moves(); ++m) moves.insert({g.edge(2 * m).from, g.edge(2 * m).to});
  for (const auto& [a, b] : moves) REQUIRE(moves.count({b, a}) == 1);
}

TEST_CASE("lattice graph: no edge crosses an impassable area") {
  World world = box_world(10.0, 6.0);
  Area line;
  line.id = "line";
  line.kind = AreaKind::kAssemblyLine;
  line.polygon.points = {{4.8, 0.0}, {5.2, 0.0}, {5.2, 4.0}, {4.8, 4.0}};
  line.poi = Vec2(5.0, 1.0);
  line.impassable = true;
  world.areas.push_back(line);
  world.finalize();
  const LatticeGraph g = build_lattice_graph(world, {});
  int crossing_above = 0;
  for (int e = 0; e < g.num_edges(); ++e) {
    const Vec2 a = g.position(g.edge(e).from), b = g.position(g.edge(e).to);
    REQUIRE_FALSE(line.polygon.intersects_segment(a, b));
    if ((a.x() < 5.0) != (b.x() < 5.0)) {
      REQUIRE(std::min(a.y(), b.y()) > 4.0);
      ++crossing_above;
    }
  }
  REQUIRE(crossing_above > 0);  // the two halves connect above the line
}

TEST_CASE("lattice graph: only the largest strongly connected component is kept, with a warning") {
  // a wall at x 6..6.4 splits an 8 x 4 room into a 6 m and a 1.6 m part
  World world = box_world(8.0, 4.0, {{6.0, 0.0, 6.4, 4.0}});
  const LatticeGraph g = build_lattice_graph(world, {});
  for (int v = 0; v < g.num_vertices(); ++v) REQUIRE(g.position(v).x() < 6.0);
  REQUIRE(g.dropped_vertices() == 4);  // x = 7.5, y = 0.5 .. 3.5
  REQUIRE(g.warnings().size() == 1);
  REQUIRE_THAT(g.warnings()[0], Contains("drops 4 vertices"));
}

TEST_CASE("lattice graph: endpoints snap to the nearest vertex, one too far away is an error naming it") {
  World world = box_world(8.0, 6.0, {{0.0, 2.5, 6.0, 6.0}});  // free: a strip y < 2.5 and x > 6
  add_endpoint(world, "near", Vec2(1.4, 1.6));
  add_all_tasks(world);
  const LatticeGraph g = build_lattice_graph(world, {});
  REQUIRE(g.position(g.area_vertex(0)).isApprox(Vec2(1.5, 1.5)));

  // an endpoint whose point of interest lies deep inside the blocked block (> 2 m from the free space)
  add_endpoint(world, "buried", Vec2(2.5, 5.5));
  add_all_tasks(world);
  REQUIRE_THROWS_AS(build_lattice_graph(world, {}), InputError);
  REQUIRE_THROWS_WITH(build_lattice_graph(world, {}), Contains("'buried'") && Contains("two lattice steps"));
}

TEST_CASE("lattice graph: tasks of the world snap to vertices in order") {
  const World world = load_world(tiny_dir());
  const LatticeGraph g = build_lattice_graph(world, {});
  REQUIRE(g.tasks().size() == world.tasks.size());
  for (std::size_t i = 0; i < world.tasks.size(); ++i) {
    const GraphTask& t = g.tasks()[i];
    REQUIRE(t.name == world.task_name(world.tasks[i]));
    REQUIRE((g.position(t.source) - world.areas[static_cast<std::size_t>(t.from_area)].poi).norm() <= 2.0);
    REQUIRE(t.source == g.area_vertex(t.from_area));
    REQUIRE(t.target == g.area_vertex(t.to_area));
  }
  REQUIRE(g.find_area("east") == world.find_area("east"));
}

TEST_CASE("lattice graph: invalid options are input errors") {
  const World world = box_world(4.0, 4.0);
  LatticeOptions opt;
  opt.spacing_m = 0.0;
  REQUIRE_THROWS_WITH(build_lattice_graph(world, opt), Contains("spacing"));
  opt = {};
  opt.connectivity = 4;
  REQUIRE_THROWS_WITH(build_lattice_graph(world, opt), Contains("8 or 16"));
  opt = {};
  opt.v_max_mps = -1.0;
  REQUIRE_THROWS_WITH(build_lattice_graph(world, opt), Contains("speed"));
  opt = {};
  opt.robot_radius_m = 5.0;
  REQUIRE_THROWS_WITH(build_lattice_graph(world, opt), Contains("no lattice point"));
}

TEST_CASE("lattice graph: the facility graph is one strongly connected part within the memory budget") {
  const World world = load_world(default_world_dir());
  const LatticeGraph g = build_lattice_graph(world, {});
  REQUIRE(g.num_vertices() > 2000);
  REQUIRE(g.tasks().size() == 72);
  REQUIRE(g.memory_bytes() < 50u * 1024 * 1024);
  // breadth-first search from vertex 0 reaches every vertex
  std::vector<char> seen(static_cast<std::size_t>(g.num_vertices()), 0);
  std::vector<int> queue{0};
  seen[0] = 1;
  for (std::size_t i = 0; i < queue.size(); ++i) {
    for (int m = g.move_begin(queue[i]); m < g.move_end(queue[i]); ++m) {
      if (!seen[static_cast<std::size_t>(g.move_target(m))]) {
        seen[static_cast<std::size_t>(g.move_target(m))] = 1;
        queue.push_back(g.move_target(m));
      }
    }
  }
  REQUIRE(static_cast<int>(queue.size()) == g.num_vertices());
}

TEST_CASE("lattice graph: with_slow_factors re-times only the slow edges, and one half gives the built graph bit for bit") {
  World world = box_world(6.0, 5.0);
  LatticeOptions opt;
  opt.v_max_mps = 1.5;
  const LatticeGraph g = build_lattice_graph(world, opt);
  // factor 0.5 everywhere: the very edges, times and totals the build made
  const LatticeGraph same = with_slow_factors(g, std::vector<double>(static_cast<std::size_t>(g.num_moves()), kSlowFactor));
  REQUIRE(same.num_edges() == g.num_edges());
  for (int e = 0; e < g.num_edges(); ++e) {
    REQUIRE(same_edge(same.edge(e), g.edge(e)));
    REQUIRE(same.edge_times()[static_cast<std::size_t>(e)] == g.edge_times()[static_cast<std::size_t>(e)]);
  }
  REQUIRE(same.total_time_s() == g.total_time_s());
  REQUIRE(same.min_time_s() == g.min_time_s());
  // other factors: the slow edge of move m at factors[m] * v_max, the full-speed edges untouched
  std::vector<double> f(static_cast<std::size_t>(g.num_moves()));
  for (std::size_t m = 0; m < f.size(); ++m) f[m] = m % 3 == 0 ? 0.3 : m % 3 == 1 ? 0.7 : 0.5;
  const LatticeGraph timed = with_slow_factors(g, f);
  double total = 0.0;
  for (int m = 0; m < g.num_moves(); ++m) {
    const Edge& full = timed.edge(2 * m);
    const Edge& slow = timed.edge(2 * m + 1);
    REQUIRE(same_edge(full, g.edge(2 * m)));
    REQUIRE(slow.speed == Speed::kSlow);
    REQUIRE(slow.speed_mps == f[static_cast<std::size_t>(m)] * 1.5);
    REQUIRE(slow.time_s == slow.length_m / (f[static_cast<std::size_t>(m)] * 1.5));
    REQUIRE(timed.edge_times()[static_cast<std::size_t>(2 * m + 1)] == slow.time_s);
    total += full.time_s + slow.time_s;
  }
  REQUIRE(timed.total_time_s() == Approx(total).epsilon(1e-12));
  REQUIRE(timed.min_time_s() == g.min_time_s());
  REQUIRE(timed.tasks().size() == g.tasks().size());
  REQUIRE(timed.positions() == g.positions());
  REQUIRE(timed.move_targets() == g.move_targets());
  // a wrong count or a factor outside (0, 1] is a programming error
  REQUIRE_THROWS_AS(with_slow_factors(g, std::vector<double>(3, 0.5)), aplnav::InternalError);
  f[0] = 0.0;
  REQUIRE_THROWS_AS(with_slow_factors(g, f), aplnav::InternalError);
  f[0] = 1.2;
  REQUIRE_THROWS_AS(with_slow_factors(g, f), aplnav::InternalError);
}

TEST_CASE("make_graph: pairs full and half edges into moves and rejects unpaired ones") {
  std::vector<Edge> edges;
  add_move_pair(edges, 0, 1, 1.0);
  add_move_pair(edges, 1, 2, 2.0);
  const LatticeGraph g = make_graph({{0, 0}, {1, 0}, {2, 0}}, edges);
  REQUIRE(g.num_moves() == 4);
  REQUIRE(g.move_end(1) - g.move_begin(1) == 2);
  edges.pop_back();
  REQUIRE_THROWS_AS(make_graph({{0, 0}, {1, 0}, {2, 0}}, edges), aplnav::InternalError);
}

TEST_CASE("lattice graph: endpoints resolve from area ids and points, bad ones are clear errors") {
  const World world = load_world(std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny");
  const LatticeGraph g = build_lattice_graph(world);
  const int west = g.find_area("west");
  REQUIRE(west >= 0);
  CHECK(resolve_endpoint(g, "west", "--from", world.name) == g.area_vertex(west));
  const int v = resolve_endpoint(g, "1.2,4.0", "--from", world.name);
  CHECK((g.position(v) - Vec2(1.2, 4.0)).norm() <= g.options().spacing_m);
  CHECK_THROWS_WITH(resolve_endpoint(g, "nowhere", "--to", world.name),
                    Contains("--to nowhere: world 'tiny' has no area 'nowhere'") && Contains("east"));
  CHECK_THROWS_WITH(resolve_endpoint(g, "50,50", "--to", world.name), Contains("farther than two lattice steps"));
  CHECK_THROWS_WITH(resolve_endpoint(g, "a,b", "--to", world.name), Contains("expected an area id or a point x,y"));
}
