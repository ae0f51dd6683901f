// Executing paths in MuJoCo: goals reached, timing, tracking accuracy, collisions and getting stuck.
#include "tests/sim/mujoco_warnings_fail.h"  // first: it configures Catch2 for listeners
#include "sim/simulation.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "models/robot_model.h"
#include "sim/scene_builder.h"
#include "worlds/world.h"

namespace fs = std::filesystem;
using namespace aplnav;
using namespace aplnav::sim;

namespace {

std::string scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("aplnav_sim_test_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

PlannedPath make_path(std::vector<Vec2> points, std::vector<double> speeds) {
  PlannedPath p;
  p.points = std::move(points);
  p.segment_speed_mps = std::move(speeds);
  return p;
}

// the tiny world's west -> east task below the central block
PlannedPath tiny_path(double v) {
  return make_path({{1.2, 4.0}, {2.5, 1.6}, {9.0, 1.6}, {10.8, 3.0}}, {v, v, v});
}

struct Fixture {
  World world;
  models::DiffDriveRobot robot;
  SceneInfo scene;
};

Fixture build(const std::string& world_dir, const std::string& urdf, const std::string& name,
              const models::RobotLoadOptions& ropt = {}) {
  Fixture f{load_world(world_dir), models::load_diffdrive_urdf(urdf, ropt), {}};
  SceneOptions opt;
  f.scene = write_scene(f.world, f.robot, opt, scratch(name));
  return f;
}

void print(const RunSummary& s) {
  UNSCOPED_INFO("outcome " << to_string(s.outcome) << ", executed " << s.executed_time_s << " s, planned "
                           << s.planned_time_s << " s, cross-track max " << s.cross_track_max_m << " m mean "
                           << s.cross_track_mean_m << " m, collisions " << s.collisions << ", goal error "
                           << s.goal_error_m << " m");
}

}  // namespace

TEST_CASE("simulation: the diffdrive robot drives a tiny-world path to its goal without collision") {
  MujocoMessageGuard guard;
  Fixture f = build(std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny", models::default_robot_urdf(), "tiny");
  Simulation sim(f.scene.xml_path, f.robot);
  const RunResult r = sim.run(tiny_path(1.0));
  print(r.summary);
  CHECK(r.summary.outcome == Outcome::kReached);
  CHECK(r.summary.collisions == 0);
  CHECK(r.summary.goal_error_m <= 0.15);
  CHECK(r.summary.cross_track_max_m < f.robot.footprint_radius_m);
  CHECK(r.summary.mujoco_warnings.empty());
  CHECK(guard.warnings().empty());
}

TEST_CASE("simulation: a facility path with a half-speed stretch runs on time, on track and at half speed") {
  MujocoMessageGuard guard;
  Fixture f = build(default_world_dir(), models::default_robot_urdf(), "facility");
  // storage_a -> dock_1 along the cross aisle and the corridor, the drop to the docks at half speed
  const PlannedPath path = make_path({{13.5, 7.25}, {22.5, 7.25}, {22.5, 19.0}, {47.0, 19.0}, {47.0, 13.0},
                                      {47.0, 7.0}, {59.5, 7.0}, {59.5, 3.0}},
                                     {1.0, 1.0, 1.0, 0.5, 0.5, 1.0, 1.0});
  Simulation sim(f.scene.xml_path, f.robot);
  const RunResult r = sim.run(path);
  print(r.summary);
  const RunSummary& s = r.summary;
  CHECK(s.outcome == Outcome::kReached);
  CHECK(s.collisions == 0);
  CHECK(s.executed_time_s <= 1.15 * s.planned_time_s);
  CHECK(s.cross_track_max_m < f.robot.footprint_radius_m);
  // half-speed segments 3 and 4: 12 m planned at 0.5 m/s
  const double half_time = s.segment_time_s[3] + s.segment_time_s[4];
  CHECK(half_time == Approx(24.0).epsilon(0.10));
  CHECK(s.mujoco_warnings.empty());
  CHECK(guard.warnings().empty());
}

TEST_CASE("simulation: the TurtleBot3 Burger drives the tiny-world path to its goal") {
  const std::string urdf =
      std::string(APLNAV_SHARED_DATA_DIR) + "/robots/turtlebot3_burger/urdf/turtlebot3_burger.urdf";
  if (!fs::exists(urdf)) {
    WARN("shared data absent: " << urdf);
    return;
  }
  MujocoMessageGuard guard;
  models::RobotLoadOptions ropt;
  ropt.packages.add_package("turtlebot3_description", fs::path(urdf).parent_path().parent_path().string());
  ropt.fallback_wheel_speed_radps = 0.22 / 0.033;  // ROBOTIS: 0.22 m/s top speed; the URDF gives no limit
  ropt.max_accel_mps2 = 0.5;
  Fixture f = build(std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny", urdf, "burger", ropt);
  Simulation sim(f.scene.xml_path, f.robot);
  // planned at 80% of the top speed, half speed on the middle stretch
  const double v = 0.8 * f.robot.max_speed_mps();
  PlannedPath path = make_path({{1.2, 4.0}, {2.5, 1.6}, {5.0, 1.6}, {7.0, 1.6}, {9.0, 1.6}, {10.8, 3.0}},
                               {v, v, 0.5 * v, v, v});
  const RunResult r = sim.run(path);
  print(r.summary);
  const RunSummary& s = r.summary;
  CHECK(s.outcome == Outcome::kReached);
  CHECK(s.collisions == 0);
  CHECK(s.executed_time_s <= 1.15 * s.planned_time_s);
  CHECK(s.cross_track_max_m < f.robot.footprint_radius_m);
  CHECK(s.segment_time_s[2] == Approx(2.0 / (0.5 * v)).epsilon(0.10));
  CHECK(s.mujoco_warnings.empty());
  CHECK(guard.warnings().empty());
}

TEST_CASE("simulation: driving into an obstacle is detected as a collision") {
  MujocoMessageGuard guard;
  Fixture f = build(std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny", models::default_robot_urdf(), "collide");
  Simulation sim(f.scene.xml_path, f.robot);
  // straight through the central block (x 5..7, y 2.5..5.5)
  const PlannedPath path = make_path({{2.0, 4.0}, {10.0, 4.0}}, {1.0});
  RunOptions opt;
  opt.stop_on_collision = true;
  const RunResult r = sim.run(path, opt);
  print(r.summary);
  CHECK(r.summary.outcome == Outcome::kCollision);
  CHECK(r.summary.collisions == 1);
  // the chassis touched the block's face at x = 5 - footprint radius
  CHECK(r.trajectory.back().x_m == Approx(5.0 - f.robot.footprint_radius_m).margin(0.05));

  // without stopping, the robot pushes against the block, makes no progress and is declared stuck
  const RunResult stuck = sim.run(path);
  print(stuck.summary);
  CHECK(stuck.summary.outcome == Outcome::kStuck);
  CHECK(stuck.summary.collisions >= 1);
  CHECK(stuck.summary.collision_time_s > 1.0);
  CHECK(guard.warnings().empty());
}

TEST_CASE("simulation: trajectory CSV round-trips and bad rows name their line") {
  const std::string dir = scratch("csv");
  std::vector<TrajectorySample> traj(3);
  for (int i = 0; i < 3; ++i) {
    traj[i].t_s = 0.02 * i;
    traj[i].x_m = 1.5 + i;
    traj[i].path_index = i;
    traj[i].cross_track_m = 0.01 * i;
  }
  write_trajectory_csv(traj, dir + "/t.csv");
  const auto back = read_trajectory_csv(dir + "/t.csv");
  REQUIRE(back.size() == 3);
  CHECK(back[2].x_m == Approx(3.5));
  CHECK(back[2].path_index == 2);
  std::ofstream(dir + "/bad.csv") << "t_s,x_m\n0,1,2\n";
  REQUIRE_THROWS_WITH(read_trajectory_csv(dir + "/bad.csv"), Catch::Matchers::Contains("bad.csv:2"));
}

TEST_CASE("simulation: the same path on the same scene gives the same trajectory") {
  Fixture f = build(std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny", models::default_robot_urdf(), "determinism");
  Simulation a(f.scene.xml_path, f.robot);
  Simulation b(f.scene.xml_path, f.robot);
  const RunResult first = a.run(tiny_path(1.0));
  const RunResult again = a.run(tiny_path(1.0));  // reset between runs
  const RunResult other = b.run(tiny_path(1.0));  // another model instance
  REQUIRE(first.trajectory.size() == again.trajectory.size());
  REQUIRE(first.trajectory.size() == other.trajectory.size());
  for (std::size_t i = 0; i < first.trajectory.size(); ++i) {
    REQUIRE(first.trajectory[i].x_m == again.trajectory[i].x_m);
    REQUIRE(first.trajectory[i].theta_rad == other.trajectory[i].theta_rad);
  }
  CHECK(first.summary.executed_time_s == other.summary.executed_time_s);
}

TEST_CASE("simulation: predefined contact pairs drive exactly as collision filtering by bits") {
  const World world = load_world(std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny");
  const auto robot = models::load_diffdrive_urdf(models::default_robot_urdf());
  SceneOptions pairs, bits;
  bits.predefined_pairs = false;
  const SceneInfo a = write_scene(world, robot, pairs, scratch("pairs"));
  const SceneInfo b = write_scene(world, robot, bits, scratch("bits"));
  Simulation with_pairs(a.xml_path, robot), with_bits(b.xml_path, robot);
  CHECK(with_pairs.model().npair == 3 + 7);
  CHECK(with_bits.model().npair == 0);
  // a clean run and a run into the block
  for (const PlannedPath& path : {tiny_path(1.0), make_path({{2.0, 4.0}, {10.0, 4.0}}, {1.0})}) {
    const RunResult p = with_pairs.run(path);
    const RunResult q = with_bits.run(path);
    CHECK(p.summary.outcome == q.summary.outcome);
    CHECK(p.summary.collisions == q.summary.collisions);
    CHECK(p.summary.executed_time_s == Approx(q.summary.executed_time_s).margin(1e-9));
    CHECK(p.trajectory.back().x_m == Approx(q.trajectory.back().x_m).margin(1e-6));
  }
}
