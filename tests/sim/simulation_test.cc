// Executing paths in MuJoCo: goals reached, timing, tracking accuracy, collisions and getting stuck.
#include "sim/simulation.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>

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
