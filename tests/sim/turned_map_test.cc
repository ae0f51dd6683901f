// A map whose origin has a yaw: the scene's floor and obstacle boxes turn with the map, and the robot
// drives the turned path as it drives the original one, its poses in the map frame.
#include "tests/sim/mujoco_warnings_fail.h"  // first: it configures Catch2 for listeners
#include "sim/simulation.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>

#include "models/robot_model.h"
#include "sim/scene_builder.h"
#include "tests/test_util.h"
#include "tests/turned_world.h"
#include "worlds/world.h"

using namespace aplnav;
using namespace aplnav::sim;

namespace {

// the tiny world's west -> east task below the central block (as in simulation_test.cc)
PlannedPath tiny_path(const test::Turn& t) {
  PlannedPath p;
  for (const Vec2& q : {Vec2(1.2, 4.0), Vec2(2.5, 1.6), Vec2(9.0, 1.6), Vec2(10.8, 3.0)}) p.points.push_back(t.point(q));
  p.segment_speed_mps = {1.0, 1.0, 1.0};
  return p;
}

}  // namespace

TEST_CASE("turned map: the robot drives the turned tiny-world path as the original, in the map frame") {
  MujocoMessageGuard guard;
  test::TempDir dir;
  const std::string tiny = std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny";
  const World plain = load_world(tiny);
  test::Turn turn;
  turn.from_origin = plain.grid.origin();
  turn.origin = Vec2(-4.0, 7.5);
  turn.yaw_rad = 1.0;
  const World turned = load_world(test::write_turned_world(tiny, dir.path() / "world", turn));
  const models::DiffDriveRobot robot = models::load_diffdrive_urdf(models::default_robot_urdf());

  const SceneInfo a = write_scene(plain, robot, SceneOptions{}, (dir.path() / "plain").string());
  const SceneInfo b = write_scene(turned, robot, SceneOptions{}, (dir.path() / "turned").string());
  CHECK(a.obstacle_boxes == b.obstacle_boxes);

  const test::Turn none{plain.grid.origin(), plain.grid.origin(), 0.0};
  const RunResult ra = Simulation(a.xml_path, robot).run(tiny_path(none));
  const RunResult rb = Simulation(b.xml_path, robot).run(tiny_path(turn));
  CHECK(ra.summary.outcome == Outcome::kReached);
  CHECK(rb.summary.outcome == Outcome::kReached);
  CHECK(rb.summary.collisions == 0);
  CHECK(rb.summary.goal_error_m <= 0.15);
  CHECK(rb.summary.cross_track_max_m == Approx(ra.summary.cross_track_max_m).margin(0.01));
  CHECK(rb.summary.executed_time_s == Approx(ra.summary.executed_time_s).margin(0.1));
  // the final pose: where the original ends, turned, and heading turned by the yaw
  const TrajectorySample& ea = ra.trajectory.back();
  const TrajectorySample& eb = rb.trajectory.back();
  CHECK((turn.point(Vec2(ea.x_m, ea.y_m)) - Vec2(eb.x_m, eb.y_m)).norm() < 0.02);
  CHECK(std::remainder(eb.theta_rad - ea.theta_rad - turn.yaw_rad, 2 * M_PI) == Approx(0.0).margin(0.02));
  CHECK(guard.warnings().empty());
}
