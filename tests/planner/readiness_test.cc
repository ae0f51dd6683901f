// The readiness check of a world for a study, on tiny worlds written inline and on the facility.
#include "planner/readiness.h"

#include <catch2/catch.hpp>

#include "tests/planner/test_worlds.h"
#include "worlds/errors.h"

using namespace aplnav;
using namespace aplnav::planner;
using namespace aplnav::planner::testing;
using Catch::Matchers::Contains;

namespace {

// The options of a check at the default lattice with this snap tolerance [m].
ScenarioOptions at(double spacing_m = 1.0, double snap_tolerance_m = 0.0) {
  ScenarioOptions o;
  o.lattice.spacing_m = spacing_m;
  o.lattice.snap_tolerance_m = snap_tolerance_m;
  return o;
}

// A 12 x 8 m hall with endpoints "a" and "b" in the open, plus whatever `extra` adds, then its tasks.
template <typename Extra>
World hall(const std::vector<std::vector<double>>& blocks, Extra extra) {
  World w = box_world(12.0, 8.0, blocks);
  add_endpoint(w, "a", Vec2(2.0, 2.0));
  add_endpoint(w, "b", Vec2(10.0, 6.0));
  extra(w);
  add_all_tasks(w);
  return w;
}
World hall() {
  return hall({}, [](World&) {});
}

}  // namespace

TEST_CASE("readiness: a hall with endpoints in the open is ready at the given lattice, the coarsest tried") {
  const World w = hall();
  const Readiness r = check_readiness(w, at());
  CHECK(r.ready());
  CHECK(r.message().empty());
  CHECK(r.tasks == 2);
  CHECK(r.endpoint_areas == 2);
  CHECK(r.snap_limit_m == 2.0);
  // (2, 2) and (10, 6) lie midway between four lattice points of a 1 m lattice at x.5
  CHECK(r.farthest_snap_m == Approx(std::sqrt(0.5)));
  REQUIRE(r.search.size() == 1);
  REQUIRE(r.coarsest);
  CHECK(r.coarsest->spacing_m == 1.0);
  CHECK(r.coarsest->vertices == r.vertices);
  CHECK(r.vertices > 0);
}

TEST_CASE("readiness: a point of interest inside an enclosed shelf is named, with its tasks, though it snaps within two steps") {
  // a shelf of 2 x 2 m with walls 0.2 m thick and a free inside; the point of interest in the middle
  const World w = hall({{5.0, 3.0, 7.0, 3.2}, {5.0, 4.8, 7.0, 5.0}, {5.0, 3.0, 5.2, 5.0}, {6.8, 3.0, 7.0, 5.0}},
                       [](World& world) { add_endpoint(world, "shelf", Vec2(6.0, 4.0)); });
  // the graph builds: the nearest vertex outside lies within two lattice steps
  CHECK_NOTHROW(build_lattice_graph(w, {}));
  const Readiness r = check_readiness(w, at());
  CHECK_FALSE(r.ready());
  REQUIRE(r.areas.size() == 1);
  CHECK(r.areas[0].area == "shelf");
  CHECK(r.areas[0].snap_m <= 2.0);
  CHECK_THAT(r.areas[0].problem, Contains("(6.00, 4.00) is enclosed") && Contains("cut off") && Contains("move it"));
  // the four tasks touching the shelf, as the world orders them
  REQUIRE(r.task_faults.size() == 4);
  CHECK(r.task_faults[0].task == "a->shelf");
  CHECK_THAT(r.task_faults[0].problem, Contains("not usable: its goal 'shelf' is at fault"));
  CHECK(r.task_faults[1].task == "b->shelf");
  CHECK(r.task_faults[2].task == "shelf->a");
  CHECK_THAT(r.task_faults[2].problem, Contains("its start 'shelf'"));
  CHECK(r.task_faults[3].task == "shelf->b");
  // no lattice helps a point that is walled in, so none is tried
  CHECK_FALSE(r.areas[0].lattice_can_fix);
  CHECK_FALSE(r.coarsest);
  CHECK(r.search.empty());
  CHECK_THAT(r.message(), Contains("world 'inline' is not usable for a study at --lattice 1 m") &&
                              Contains("area 'shelf': its point of interest") && Contains("task shelf->b: not usable") &&
                              Contains("no lattice helps while the point of interest of 'shelf' lies off the map, in an "
                                       "obstacle or enclosed; move it"));
}

TEST_CASE("readiness: a point of interest in a slot too narrow for the robot snaps behind the shelf wall and is named") {
  // two shelves with a 0.4 m slot between them, open at both ends: the slot is the hall's free space,
  // but no vertex fits in it and the nearest lies 1.58 m away behind a shelf
  const World w = hall({{5.0, 2.0, 5.8, 6.0}, {6.2, 2.0, 7.0, 6.0}},
                       [](World& world) { add_endpoint(world, "slot", Vec2(6.0, 4.0)); });
  const Readiness r = check_readiness(w, at());
  REQUIRE(r.areas.size() == 1);
  CHECK(r.areas[0].area == "slot");
  CHECK(r.areas[0].snap_m == Approx(std::sqrt(1.5 * 1.5 + 0.5 * 0.5)));
  CHECK_THAT(r.areas[0].problem, Contains("the straight way to the vertex it snaps to") && Contains("is blocked at") &&
                                     Contains("in an obstacle cell (occupied)") && Contains("behind it"));
  CHECK(r.areas[0].lattice_can_fix);
  CHECK(r.task_faults.size() == 4);
  // every lattice is tried, and none fits a vertex in the slot
  CHECK_FALSE(r.coarsest);
  CHECK(r.search.size() == 8);
  CHECK_THAT(r.message(), Contains("no lattice of 1, 0.75, 0.5, 0.35, 0.25, 0.2, 0.15, 0.1 m makes every task work"));
  // a robot of 0.15 m radius fits at 0.1 m, where the slot's own vertex sees the point
  ScenarioOptions small = at();
  small.lattice.robot_radius_m = 0.15;
  const Readiness s = check_readiness(w, small);
  REQUIRE(s.coarsest);
  CHECK(s.coarsest->spacing_m < 1.0);
}

TEST_CASE("readiness: a point of interest in an obstacle or off the map is named") {
  const World w = hall({{5.0, 3.0, 7.0, 5.0}}, [](World& world) {
    add_endpoint(world, "solid", Vec2(6.0, 4.0));
    add_endpoint(world, "away", Vec2(20.0, 4.0));
  });
  const Readiness r = check_readiness(w, at());
  REQUIRE(r.areas.size() == 2);
  CHECK(r.areas[0].area == "solid");
  CHECK_THAT(r.areas[0].problem, Contains("lies in an obstacle cell (occupied)") && Contains("move it into free space"));
  CHECK(r.areas[1].area == "away");
  CHECK_THAT(r.areas[1].problem, Contains("lies off the map") && Contains("move it onto the map"));
  // every task touches one of them but a->b and b->a
  CHECK(r.task_faults.size() == 12 - 2);
  CHECK(r.search.empty());
  CHECK_THAT(r.message(), Contains("no lattice helps while the point of interest of 'solid', 'away' lies off the map"));
}

TEST_CASE("readiness: a snap tolerance the lattice cannot keep names the areas, and the search finds the coarsest that does") {
  const World w = hall();
  const Readiness r = check_readiness(w, at(1.0, 0.1));
  CHECK(r.snap_limit_m == 0.1);
  REQUIRE(r.areas.size() == 2);
  CHECK_THAT(r.areas[0].problem, Contains("lies 0.71 m from the nearest graph vertex") &&
                                     Contains("farther than the snap tolerance 0.1 m") && Contains("--snap-tolerance"));
  CHECK_THAT(r.task_faults[0].problem, Contains("both its start 'a' and its goal 'b' are at fault"));
  // (2, 2) is 0.177, 0.354, 0.106, 0.177 and 0.141 m from the lattices of 0.75 down to 0.2 m and 0.035 m
  // from that of 0.15 m, where (10, 6) is 0.079 m from its vertex
  REQUIRE(r.coarsest);
  CHECK(r.coarsest->spacing_m == 0.15);
  CHECK(r.search.size() == 7);
  CHECK(r.search[3].spacing_m == 0.35);
  CHECK(r.search[3].areas_at_fault == 2);
  CHECK_THAT(r.message(), Contains("snap tolerance 0.1 m:") && Contains("every task works at --lattice 0.15 m") &&
                              Contains("the coarsest of 1, 0.75, 0.5, 0.35, 0.25, 0.2, 0.15 m"));
  // a tolerance the lattice keeps
  CHECK(check_readiness(w, at(1.0, 0.8)).ready());
}

TEST_CASE("readiness: two endpoints on one vertex make their tasks faults, a finer lattice parts them") {
  // (2, 2) lies midway between four vertices and snaps to the first, (1.5, 1.5), as (1.7, 1.7) does
  const World w = hall({}, [](World& world) { add_endpoint(world, "c", Vec2(1.7, 1.7)); });
  const Readiness r = check_readiness(w, at());
  CHECK(r.areas.empty());
  REQUIRE(r.task_faults.size() == 2);
  CHECK(r.task_faults[0].task == "a->c");
  CHECK_THAT(r.task_faults[0].problem, Contains("both ends snap to the vertex (1.50, 1.50)") && Contains("finer --lattice"));
  CHECK(r.task_faults[1].task == "c->a");
  REQUIRE(r.coarsest);
  CHECK(r.coarsest->spacing_m < 1.0);
}

TEST_CASE("readiness: a spacing that is not listed is tried in its place") {
  CHECK(readiness_spacings(1.0) == std::vector<double>{1.0, 0.75, 0.5, 0.35, 0.25, 0.2, 0.15, 0.1});
  CHECK(readiness_spacings(0.6) == std::vector<double>{1.0, 0.75, 0.6, 0.5, 0.35, 0.25, 0.2, 0.15, 0.1});
  CHECK(readiness_spacings(2.0).front() == 2.0);
  // a hall ready at 0.6 m, checked there: the coarsest is the first of 1, 0.75 and 0.6 that works
  const Readiness r = check_readiness(hall(), at(0.6));
  CHECK(r.ready());
  REQUIRE(r.coarsest);
  CHECK(r.coarsest->spacing_m == 1.0);
  CHECK(r.lattice.spacing_m == 0.6);
}

TEST_CASE("readiness: a world without tasks is not usable for a study, and says what to add") {
  const World w = box_world(12.0, 8.0);
  const Readiness r = check_readiness(w, at());
  CHECK_FALSE(r.ready());
  CHECK(r.search.empty());
  CHECK(r.vertices > 0);
  CHECK_THAT(r.message(), Contains("not usable for a study: world 'inline' has no tasks") &&
                              Contains("at least two endpoint areas"));
}

TEST_CASE("readiness: bad options are refused as Scenario::load refuses them") {
  const World w = hall();
  CHECK_THROWS_WITH(check_readiness(w, at(1.0, -1.0)), Contains("snap tolerance -1 m is invalid"));
  CHECK_THROWS_WITH(check_readiness(w, at(0.0)), Contains("lattice spacing 0 m is invalid"));
  ScenarioOptions o = at();
  o.eps = 2.0;
  CHECK_THROWS_WITH(check_readiness(w, o), Contains("eps 2 is outside (0, 1)"));
  o = at();
  o.lattice.robot_radius_m = 5.0;
  CHECK_THROWS_AS(check_readiness(w, o), InputError);
}

TEST_CASE("readiness: the facility is ready at the default options, and Scenario::load agrees") {
  const Readiness r = check_readiness(ScenarioOptions{});
  CHECK(r.ready());
  CHECK(r.world == "facility");
  CHECK(r.tasks == 72);
  CHECK(r.endpoint_areas == 9);
  REQUIRE(r.coarsest);
  CHECK(r.coarsest->spacing_m == 1.0);
  CHECK(r.vertices == Scenario::load(ScenarioOptions{}).graph().num_vertices());
}

TEST_CASE("lattice graph: the snap tolerance decides which endpoint areas snap, and nothing else") {
  World w = box_world(12.0, 8.0, {{4.6, 2.0, 7.4, 6.0}});
  add_endpoint(w, "a", Vec2(2.0, 2.0));
  add_endpoint(w, "far", Vec2(6.0, 4.0));  // in the block, 2.55 m from the nearest vertices, e.g. (3.5, 3.5)
  add_all_tasks(w);
  LatticeOptions o;
  CHECK_THROWS_WITH(build_lattice_graph(w, o), Contains("'far'") && Contains("two lattice steps (2 m)") &&
                                                   Contains("--snap-tolerance"));
  o.snap_tolerance_m = 3.0;
  const LatticeGraph g = build_lattice_graph(w, o);
  CHECK(g.area_vertex(1) >= 0);
  CHECK((g.position(g.area_vertex(1)) - Vec2(6.0, 4.0)).norm() == Approx(std::sqrt(2.5 * 2.5 + 0.5 * 0.5)));
  CHECK(snap_limit_m(g.options()) == 3.0);
  // the same vertices and edges as without it
  LatticeOptions plain;
  World open = w;
  open.areas.pop_back();
  add_all_tasks(open);
  const LatticeGraph h = build_lattice_graph(open, plain);
  CHECK(g.positions() == h.positions());
  CHECK(g.edge_times() == h.edge_times());
  o.snap_tolerance_m = 1.0;
  CHECK_THROWS_WITH(build_lattice_graph(w, o), Contains("the snap tolerance (1 m)"));
}
