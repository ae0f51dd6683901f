// Property: a random planned task, on any map, for any robot, at the default clearance
// (sim::planning_clearance_m: the chassis' circumscribed radius plus the tracker's cross-track bound),
// is driven in MuJoCo to the point asked for without touching an obstacle, without getting stuck,
// within the tracker's cross-track bound and the goal tolerance; or the planner refuses with a reason.
// Maps: every public map in ../shared/data/maps (SLAM scans with speckle), and warehouse floors made
// here from a seed with aisles of 2.5 robot diameters, SLAM-like speckle and ragged walls. Robots: our
// diffdrive, the TurtleBot3 Burger (shared data) and a robot whose box sits far behind its axle.
// The default test drives a few short tasks per map and robot; the `long` one (execution_property_long)
// drives 16 tasks of any length on each.
#include "tests/sim/mujoco_warnings_fail.h"  // first: it configures Catch2 for listeners

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "models/robot_model.h"
#include "planner/lattice_graph.h"
#include "planner/scenario.h"
#include "planner/search.h"
#include "sim/scene_builder.h"
#include "sim/simulation.h"
#include "tests/test_util.h"
#include "worlds/errors.h"
#include "worlds/world.h"

#ifndef APLNAV_PROPERTY_TASKS
#define APLNAV_PROPERTY_TASKS 3       // tasks per map and robot
#endif
#ifndef APLNAV_PROPERTY_REACH_M
#define APLNAV_PROPERTY_REACH_M 6.0   // goals within this distance of the start [m] (0: anywhere)
#endif
#ifndef APLNAV_PROPERTY_NAME
#define APLNAV_PROPERTY_NAME "execution property: random tasks on SLAM maps and generated aisles reach the goal asked for, touching nothing"
#endif

namespace fs = std::filesystem;
using namespace aplnav;
using namespace aplnav::sim;

namespace {

struct RobotCase {
  std::string name;
  models::DiffDriveRobot robot;
  double lattice_m = 0.1;  // fine enough to plan in aisles of 2.5 diameters
};

// a robot with its base box well behind the axle: its circumscribed radius about B is much larger than
// the box's half width, as a rear-heavy cart's is
std::string rear_box_urdf(const aplnav::test::TempDir& dir) {
  return dir.write("rear_box.urdf", R"(<?xml version="1.0"?>
<robot name="rear_box">
  <link name="base_link">
    <collision><origin xyz="-0.12 0 0.12"/><geometry><box size="0.44 0.30 0.16"/></geometry></collision>
    <inertial><origin xyz="-0.1 0 0.1"/><mass value="6"/><inertia ixx="0.06" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.12"/></inertial>
  </link>
  <joint name="wheel_left_joint" type="continuous"><parent link="base_link"/><child link="wheel_left_link"/>
    <origin xyz="0 0.17 0.05" rpy="-1.5708 0 0"/><axis xyz="0 0 1"/><limit velocity="16" effort="4"/></joint>
  <link name="wheel_left_link">
    <collision><geometry><cylinder radius="0.05" length="0.03"/></geometry></collision>
    <inertial><mass value="0.3"/><inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0004"/></inertial>
  </link>
  <joint name="wheel_right_joint" type="continuous"><parent link="base_link"/><child link="wheel_right_link"/>
    <origin xyz="0 -0.17 0.05" rpy="-1.5708 0 0"/><axis xyz="0 0 1"/><limit velocity="16" effort="4"/></joint>
  <link name="wheel_right_link">
    <collision><geometry><cylinder radius="0.05" length="0.03"/></geometry></collision>
    <inertial><mass value="0.3"/><inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0004"/></inertial>
  </link>
  <joint name="caster_joint" type="fixed"><parent link="base_link"/><child link="caster_link"/><origin xyz="-0.30 0 0.02"/></joint>
  <link name="caster_link">
    <collision><geometry><sphere radius="0.02"/></geometry></collision>
    <inertial><mass value="0.05"/><inertia ixx="0.00001" ixy="0" ixz="0" iyy="0.00001" iyz="0" izz="0.00001"/></inertial>
  </link>
</robot>
)");
}

std::vector<RobotCase> robots(const aplnav::test::TempDir& dir) {
  std::vector<RobotCase> out;
  out.push_back({"diffdrive", models::load_diffdrive_urdf(models::default_robot_urdf()), 0.1});
  out.push_back({"rear_box", models::load_diffdrive_urdf(rear_box_urdf(dir)), 0.1});
  const std::string burger =
      std::string(APLNAV_SHARED_DATA_DIR) + "/robots/turtlebot3_burger/urdf/turtlebot3_burger.urdf";
  if (fs::exists(burger)) {
    models::RobotLoadOptions o;
    o.packages.add_package("turtlebot3_description", fs::path(burger).parent_path().parent_path().string());
    o.fallback_wheel_speed_radps = 0.22 / 0.033;  // ROBOTIS: 0.22 m/s; the URDF gives no limit
    o.max_accel_mps2 = 0.5;
    out.push_back({"burger", models::load_diffdrive_urdf(burger, o), 0.05});
  }
  return out;
}

// every map.yaml-like file in the shared maps folder
std::vector<std::string> shared_maps() {
  std::vector<std::string> out;
  const fs::path dir = fs::path(APLNAV_SHARED_DATA_DIR) / "maps";
  if (!fs::exists(dir)) return out;
  for (const auto& folder : fs::directory_iterator(dir)) {
    if (!folder.is_directory()) continue;
    for (const auto& f : fs::directory_iterator(folder.path())) {
      if (f.path().extension() == ".yaml") out.push_back(f.path().string());
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

// A warehouse floor as a SLAM scan would give it, at 0.05 m: an outer wall, two columns of four racks
// (4 m x 0.6 m) with aisles `aisle_m` wide between and around them, a rack turned by 30 degrees in the
// east cross aisle's place, speckle (isolated occupied cells and pairs in free space), ragged wall
// edges and unknown patches. Returns the map.yaml.
std::string warehouse_map(const aplnav::test::TempDir& dir, const std::string& name, double aisle_m,
                          std::uint64_t seed) {
  const double res = 0.05, wall = 0.15, rack_l = 4.0, rack_d = 0.6, w_ = aisle_m;
  const double width = 2 * wall + 3 * w_ + 2 * rack_l + w_ + 1.5, height = 2 * wall + w_ + 4 * (rack_d + w_);
  const int nx = static_cast<int>(std::ceil(width / res)), ny = static_cast<int>(std::ceil(height / res));
  std::vector<std::uint8_t> occ(static_cast<std::size_t>(nx) * ny, 0);  // 0 free, 1 occupied, 2 unknown
  auto at = [&](int x, int y) -> std::uint8_t& { return occ[static_cast<std::size_t>(y) * nx + x]; };
  auto fill = [&](double x0, double y0, double x1, double y1) {
    for (int y = 0; y < ny; ++y) {
      for (int x = 0; x < nx; ++x) {
        const double cx = (x + 0.5) * res, cy = (y + 0.5) * res;
        if (cx >= x0 && cx <= x1 && cy >= y0 && cy <= y1) at(x, y) = 1;
      }
    }
  };
  // walls and racks
  fill(0, 0, width, wall);
  fill(0, height - wall, width, height);
  fill(0, 0, wall, height);
  fill(width - wall, 0, width, height);
  for (int column = 0; column < 2; ++column) {
    const double x0 = wall + w_ + column * (rack_l + w_);
    for (int row = 0; row < 4; ++row) {
      const double y0 = wall + w_ + row * (rack_d + w_);
      fill(x0, y0, x0 + rack_l, y0 + rack_d);
    }
  }
  // a turned rack (1.5 m x 0.4 m at 30 degrees) in the east bay
  const double cx = wall + 3 * w_ + 2 * rack_l + 0.5 * (w_ + 1.5) - 0.5 * w_, cy = 0.5 * height;
  const double c = std::cos(M_PI / 6), s = std::sin(M_PI / 6);
  for (int y = 0; y < ny; ++y) {
    for (int x = 0; x < nx; ++x) {
      const double dx = (x + 0.5) * res - cx, dy = (y + 0.5) * res - cy;
      if (std::abs(c * dx + s * dy) <= 0.2 && std::abs(-s * dx + c * dy) <= 0.75) at(x, y) = 1;
    }
  }
  // SLAM noise: ragged edges (free cells next to an obstacle), speckle, unknown patches
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0, 1);
  std::vector<std::uint8_t> edge(occ.size(), 0);
  for (int y = 1; y + 1 < ny; ++y) {
    for (int x = 1; x + 1 < nx; ++x) {
      if (at(x, y) != 0) continue;
      edge[static_cast<std::size_t>(y) * nx + x] = at(x - 1, y) == 1 || at(x + 1, y) == 1 || at(x, y - 1) == 1 || at(x, y + 1) == 1;
    }
  }
  for (std::size_t i = 0; i < occ.size(); ++i) {
    if (edge[i] && u01(rng) < 0.3) occ[i] = 1;
  }
  for (int y = 1; y + 1 < ny; ++y) {
    for (int x = 1; x + 1 < nx; ++x) {
      if (at(x, y) != 0 || u01(rng) >= 0.003) continue;
      at(x, y) = 1;
      if (u01(rng) < 0.3) at(x + (u01(rng) < 0.5 ? 1 : 0), y + (u01(rng) < 0.5 ? 0 : 1)) = 1;
    }
  }
  for (int patch = 0; patch < 3; ++patch) {
    const int px = 1 + static_cast<int>(u01(rng) * (nx - 6)), py = 1 + static_cast<int>(u01(rng) * (ny - 6));
    for (int y = py; y < py + 4; ++y) {
      for (int x = px; x < px + 4; ++x) {
        if (at(x, y) == 0 && u01(rng) < 0.5) at(x, y) = 2;
      }
    }
  }
  // trinary PGM, first row at the top
  std::string pgm = "P5\n" + std::to_string(nx) + " " + std::to_string(ny) + "\n255\n";
  for (int y = ny - 1; y >= 0; --y) {
    for (int x = 0; x < nx; ++x) pgm += static_cast<char>(at(x, y) == 1 ? 0 : at(x, y) == 2 ? 205 : 254);
  }
  dir.write(name + "/map.pgm", pgm);
  return dir.write(name + "/map.yaml", "image: map.pgm\nresolution: 0.05\norigin: [-3.0, -2.0, 0.0]\nnegate: 0\n"
                                       "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
}

struct Tally {
  int runs = 0, reached = 0, collisions = 0, stuck = 0, refused = 0;
  double cross_track_max_m = 0, goal_error_max_m = 0, executed_s = 0, planned_s = 0;
  int boxes = 0, boxes_unfilled = 0, vertices = 0;
  bool height_field = false;  // the obstacles as one height field (boxes then 0)
};

// a point near vertex v, a fraction of a lattice step off, from which the robot can drive to v; v's
// position when the offset one is not clear
Vec2 requested_near(const planner::Scenario& sc, int v, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> off(-0.45, 0.45);
  const Vec2 at = sc.graph().position(v);
  const Vec2 p = at + sc.lattice().spacing_m * Vec2(off(rng), off(rng));
  return planner::segment_clear(sc.world(), at, p, sc.lattice().robot_radius_m) ? p : at;
}

// Drives `tasks` random tasks on the map with the robot and counts what happened; every run is
// checked as it ends.
Tally drive_tasks(const std::string& map_yaml, const RobotCase& rc, int tasks, double reach_m, std::uint64_t seed) {
  Tally t;
  const models::DiffDriveRobot& robot = rc.robot;
  planner::ScenarioOptions o;
  o.world = map_yaml;
  o.rules_path = "none";
  o.lattice.spacing_m = rc.lattice_m;
  o.lattice.robot_radius_m = planning_clearance_m(robot);
  o.lattice.v_max_mps = std::min(1.0, 0.8 * robot.max_speed_mps());
  std::optional<planner::Scenario> loaded;
  try {
    loaded = planner::Scenario::load(o);
  } catch (const InputError& e) {
    // planning may refuse, with a reason
    INFO(map_yaml << " with " << rc.name << ": " << e.what());
    CHECK(std::string(e.what()).size() > 20);
    t.refused = tasks;
    return t;
  }
  const planner::Scenario& sc = *loaded;
  t.vertices = sc.graph().num_vertices();
  const planner::Weights w = sc.weights("initial");
  aplnav::test::TempDir dir;
  const SceneInfo scene = write_scene(sc.world(), robot, SceneOptions{}, dir.file("scene"));
  t.boxes = scene.obstacle_boxes;
  t.height_field = scene.height_field;
  t.boxes_unfilled = static_cast<int>(obstacle_rectangles(sc.world()).size());
  Simulation simulation(scene.xml_path, robot);

  std::mt19937_64 rng(seed);
  const int n = sc.graph().num_vertices();
  std::uniform_int_distribution<int> pick(0, n - 1);
  planner::SearchWorkspace ws;
  for (int k = 0; k < tasks; ++k) {
    // a start, and a goal at least 1 m away (and within reach_m when given)
    const int a = pick(rng);
    int b = a;
    for (int tries = 0; tries < 1000; ++tries) {
      b = pick(rng);
      const double d = (sc.graph().position(b) - sc.graph().position(a)).norm();
      if (d >= 1.0 && (reach_m <= 0 || d <= reach_m)) break;
      b = a;
    }
    if (b == a) continue;
    const Vec2 from = requested_near(sc, a, rng), to = requested_near(sc, b, rng);
    // the lattice path with the legs to and from the requested points
    PlannedPath path;
    path.points.push_back(from);
    for (const auto& wp : planner::waypoints(sc.graph(), sc.plan(w, a, b, ws))) {
      path.points.push_back(wp.position_m);
      if (wp.speed_mps > 0) path.segment_speed_mps.push_back(wp.speed_mps);
    }
    path.segment_speed_mps.insert(path.segment_speed_mps.begin(), path.segment_speed_mps.front());
    path.points.push_back(to);
    path.segment_speed_mps.push_back(path.segment_speed_mps.back());

    const RunResult r = simulation.run(path);
    const RunSummary& s = r.summary;
    ++t.runs;
    t.reached += s.outcome == Outcome::kReached;
    t.collisions += s.collisions;
    t.stuck += s.outcome == Outcome::kStuck;
    t.cross_track_max_m = std::max(t.cross_track_max_m, s.cross_track_max_m);
    t.goal_error_max_m = std::max(t.goal_error_max_m, s.goal_error_m);
    t.executed_s += s.executed_time_s;
    t.planned_s += s.planned_time_s;
    INFO(map_yaml << " with " << rc.name << ", task " << k << ": (" << from.x() << ", " << from.y() << ") -> ("
                  << to.x() << ", " << to.y() << "), " << path.points.size() << " points: " << to_string(s.outcome)
                  << ", " << s.collisions << " collisions, cross-track max " << s.cross_track_max_m << " m (bound "
                  << s.cross_track_bound_m << "), goal error " << s.goal_error_m << " m (tolerance "
                  << s.goal_tolerance_m << "), executed " << s.executed_time_s << " s, planned " << s.planned_time_s
                  << " s");
    const bool ok = s.outcome == Outcome::kReached && s.collisions == 0 && s.cross_track_max_m <= s.cross_track_bound_m &&
                    s.goal_error_m <= s.goal_tolerance_m;
    if (const char* dump = std::getenv("APLNAV_PROPERTY_DUMP"); dump && !ok) {
      // for a look at what went wrong: the path (x_m,y_m,speed_mps) and the trajectory
      const std::string stem = std::string(dump) + "/" + rc.name + "_" + fs::path(map_yaml).parent_path().filename().string() +
                               "_" + std::to_string(k);
      std::ofstream out(stem + "_path.csv");
      for (std::size_t i = 0; i < path.points.size(); ++i) {
        out << path.points[i].x() << "," << path.points[i].y() << ","
            << (i < path.segment_speed_mps.size() ? path.segment_speed_mps[i] : 0.0) << "\n";
      }
      write_trajectory_csv(r.trajectory, stem + "_trajectory.csv");
    }
    CHECK(s.outcome == Outcome::kReached);
    CHECK(s.collisions == 0);
    CHECK(s.cross_track_max_m <= s.cross_track_bound_m);
    CHECK(s.goal_error_m <= s.goal_tolerance_m);
    CHECK(s.mujoco_warnings.empty());
  }
  return t;
}

void property(int tasks, double reach_m) {
  MujocoMessageGuard guard;
  aplnav::test::TempDir dir;
  const std::vector<RobotCase> cases = robots(dir);
  std::uint64_t seed = 1;
  std::printf("%-28s %-10s %8s %6s %6s %7s %6s %6s %6s %8s %8s %6s\n", "map", "robot", "vertices", "geoms", "raw",
              "runs", "reach", "coll", "stuck", "xte max", "goal err", "ratio");
  for (const RobotCase& rc : cases) {
    // the shared maps, then a generated floor with aisles of 2.5 diameters of this robot
    std::vector<std::string> maps = shared_maps();
    maps.push_back(warehouse_map(dir, "generated_" + rc.name, 2.5 * 2 * rc.robot.footprint_radius_m, 7 + seed));
    for (const std::string& map : maps) {
      const Tally t = drive_tasks(map, rc, tasks, reach_m, seed++);
      std::printf("%-28s %-10s %8d %6s %6d %7d %6d %6d %6d %8.4f %8.4f %6.3f\n",
                  fs::path(map).parent_path().filename().string().c_str(), rc.name.c_str(), t.vertices,
                  t.height_field ? "hfield" : std::to_string(t.boxes).c_str(),
                  t.boxes_unfilled, t.runs, t.reached, t.collisions, t.stuck, t.cross_track_max_m, t.goal_error_max_m,
                  t.planned_s > 0 ? t.executed_s / t.planned_s : 0.0);
      std::fflush(stdout);
      // the default clearance keeps these maps plannable for every robot here
      CHECK(t.refused == 0);
      CHECK(t.runs > 0);
      // speckle does not cost hundreds of geoms: past the box budget the grid is one height field
      CHECK((t.height_field ? 1 : t.boxes) <= SceneOptions{}.max_obstacle_boxes);
    }
  }
  CHECK(guard.warnings().empty());
}

}  // namespace

TEST_CASE(APLNAV_PROPERTY_NAME) {
  property(APLNAV_PROPERTY_TASKS, APLNAV_PROPERTY_REACH_M);
}
