// The path tracker on an ideal unicycle plant: it follows, respects limits, plans speeds, stops, and
// notices when it does not move.
#include "sim/path_tracker.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "worlds/errors.h"

using namespace aplnav;
using namespace aplnav::sim;
using Catch::Matchers::Contains;

namespace {

models::DiffDriveRobot test_robot() {
  models::DiffDriveRobot r;
  r.wheel_radius_m = 0.1;
  r.track_width_m = 0.4;
  r.footprint_radius_m = 0.3;
  r.wheel_speed_limit_radps = 15;  // 1.5 m/s
  r.max_accel_mps2 = 1.0;
  return r;
}

PlannedPath l_path() {
  PlannedPath p;
  p.points = {{0, 0}, {5, 0}, {5, 5}, {5, 10}};
  p.segment_speed_mps = {1.0, 0.5, 1.0};
  return p;
}

struct Drive {
  double time_s = 0;
  double max_cross_track = 0;
  double max_wheel = 0;
  double max_wheel_change = 0;
  double speed_mid_half = 0;  // measured at y = 2.5 on the half-speed segment
  TrackerStatus status = TrackerStatus::kTracking;
  RobotPose pose;
};

// integrates the commanded wheel rates exactly (no slip, no lag) from the path's start
Drive drive(const models::DiffDriveRobot& robot, const PlannedPath& path, bool frozen = false) {
  PathTracker tracker(robot, path, default_tracker_params(robot));
  Drive out;
  // at the path's start facing its first segment, as a simulation starts
  RobotPose& p = out.pose;
  const Vec2 first = path.points[1] - path.points[0];
  p = RobotPose{path.points[0].x(), path.points[0].y(), std::atan2(first.y(), first.x())};
  const double dt = 0.005;
  double last_l = 0, last_r = 0;
  for (int i = 0; i < 100000; ++i) {
    const TrackerCommand c = tracker.update(p, out.time_s, dt);
    out.status = c.status;
    if (c.status == TrackerStatus::kStuck) break;
    if (c.status == TrackerStatus::kReached && std::abs(c.left_radps) + std::abs(c.right_radps) < 1e-12) break;
    out.max_cross_track = std::max(out.max_cross_track, c.cross_track_m);
    out.max_wheel = std::max({out.max_wheel, std::abs(c.left_radps), std::abs(c.right_radps)});
    out.max_wheel_change = std::max({out.max_wheel_change, std::abs(c.left_radps - last_l), std::abs(c.right_radps - last_r)});
    last_l = c.left_radps;
    last_r = c.right_radps;
    if (!frozen) {
      const double v = 0.5 * robot.wheel_radius_m * (c.left_radps + c.right_radps);
      const double w = robot.wheel_radius_m * (c.right_radps - c.left_radps) / robot.track_width_m;
      p.x_m += v * std::cos(p.theta_rad) * dt;
      p.y_m += v * std::sin(p.theta_rad) * dt;
      p.theta_rad += w * dt;
      if (std::abs(p.y_m - 2.5) < 0.01 && p.x_m > 4) out.speed_mid_half = v;
    }
    out.time_s += dt;
  }
  return out;
}

}  // namespace

TEST_CASE("path tracker: an L-shaped path is followed to the goal within the cross-track bound, stopping at its corners") {
  const auto robot = test_robot();
  const Drive d = drive(robot, l_path());
  const TrackerParams params = default_tracker_params(robot);
  CHECK(d.status == TrackerStatus::kReached);
  CHECK(std::hypot(d.pose.x_m - 5, d.pose.y_m - 10) <= 0.5 * params.goal_tolerance_m + 1e-3);
  CHECK(d.max_cross_track <= params.cross_track_bound_m);
  // a right angle is a stop-and-turn corner: each costs braking, a quarter turn and speeding up again
  // (about 3.5 s here), on top of the 20 s planned
  INFO("time " << d.time_s << " s");
  CHECK(d.time_s <= l_path().planned_time_s() + 2 * 4.0);
  CHECK(d.speed_mid_half == Approx(0.5).margin(0.01));
  PathTracker tracker(robot, l_path(), params);
  CHECK(tracker.stop_corner() == std::vector<char>{0, 1, 0, 0});
}

TEST_CASE("path tracker: the clearance a planner keeps is the footprint radius plus the cross-track bound") {
  const auto robot = test_robot();
  const TrackerParams params = default_tracker_params(robot);
  CHECK(params.cross_track_bound_m == Approx(0.06));  // 20% of 0.3 m
  CHECK(params.corner_cut_m == Approx(0.03));
  CHECK(planning_clearance_m(robot) == Approx(0.37));  // + 1 cm slack
  auto small = robot;
  small.footprint_radius_m = 0.1;
  CHECK(default_tracker_params(small).cross_track_bound_m == Approx(0.025));  // at least 2.5 cm
}

TEST_CASE("path tracker: a 16-connected lattice path with jogs and 45-degree turns stays within the cross-track bound") {
  // the turns a 16-connected lattice makes: 26.6 degrees out and back, 26.6 + 18.4 = 45 within a
  // step, 45 and 63.4 degrees, at 0.1 m spacing and full speed
  const auto robot = test_robot();
  PlannedPath p;
  p.points = {{0, 0}, {1.5, 0}, {1.7, 0.1}, {2.5, 0.1}, {2.7, 0.2}, {2.8, 0.3}, {3.6, 1.1}, {3.7, 1.3}, {3.7, 2.5}, {3.6, 2.7}, {3.6, 3.5}};
  p.segment_speed_mps.assign(p.points.size() - 1, 1.0);
  const Drive d = drive(robot, p);
  CHECK(d.status == TrackerStatus::kReached);
  CHECK(d.max_cross_track <= default_tracker_params(robot).cross_track_bound_m);
}

TEST_CASE("path tracker: reached only within the goal tolerance, a robot pushed off its goal drives back") {
  const auto robot = test_robot();
  PlannedPath p;
  p.points = {{0, 0}, {2, 0}};
  p.segment_speed_mps = {1.0};
  PathTracker tracker(robot, p, default_tracker_params(robot));
  const double tol = default_tracker_params(robot).goal_tolerance_m;
  // standing 0.3 tolerances short of the goal: reached; pushed 1.5 tolerances away: tracking again
  RobotPose at{2 - 0.3 * tol, 0, 0};
  CHECK(tracker.update(at, 0.0, 0.005).status == TrackerStatus::kReached);
  RobotPose pushed{2 - 1.5 * tol, 0, 0};
  const TrackerCommand c = tracker.update(pushed, 0.005, 0.005);
  CHECK(c.status == TrackerStatus::kTracking);
  CHECK(c.goal_distance_m == Approx(1.5 * tol));
}

TEST_CASE("path tracker: wheel speed and acceleration limits hold at every step") {
  const auto robot = test_robot();
  const Drive d = drive(robot, l_path());
  CHECK(d.max_wheel <= robot.wheel_speed_limit_radps + 1e-9);
  CHECK(d.max_wheel_change <= robot.max_accel_mps2 / robot.wheel_radius_m * 0.005 + 1e-9);
}

TEST_CASE("path tracker: planned speeds above the robot's top speed are capped by the wheel limit") {
  auto robot = test_robot();
  robot.wheel_speed_limit_radps = 5;  // 0.5 m/s
  PlannedPath p;
  p.points = {{0, 0}, {10, 0}};
  p.segment_speed_mps = {2.0};
  const Drive d = drive(robot, p);
  CHECK(d.status == TrackerStatus::kReached);
  CHECK(d.max_wheel <= 5 + 1e-9);
}

TEST_CASE("path tracker: a robot that does not move is declared stuck") {
  const auto robot = test_robot();
  const Drive d = drive(robot, l_path(), /*frozen=*/true);
  CHECK(d.status == TrackerStatus::kStuck);
  CHECK(d.time_s == Approx(default_tracker_params(robot).stuck_time_s).margin(0.1));
}

TEST_CASE("path tracker: invalid paths are rejected with what is wrong") {
  PlannedPath p;
  p.points = {{0, 0}};
  CHECK_THROWS_WITH(validate_path(p), Contains("at least a start and a goal"));
  p.points = {{0, 0}, {1, 0}};
  CHECK_THROWS_WITH(validate_path(p), Contains("one speed per segment"));
  p.segment_speed_mps = {0.0};
  CHECK_THROWS_WITH(validate_path(p), Contains("positive"));
  p.points = {{1, 1}, {1, 1}};
  p.segment_speed_mps = {1.0};
  CHECK_THROWS_WITH(validate_path(p), Contains("zero length"));
  CHECK(l_path().planned_time_s() == Approx(5 + 10 + 5));
  CHECK(l_path().length_m() == Approx(15));
}

TEST_CASE("path tracker: paths read from CSV take each line's speed for the segment it starts") {
  const auto dir = std::filesystem::temp_directory_path() / "aplnav_path_csv_test";
  std::filesystem::create_directories(dir);
  std::ofstream((dir / "p.csv").string()) << "x_m,y_m,speed_mps\n# a comment\n0,0,1.0\n5, 0, 0.5\n\n5,5,0\n";
  const PlannedPath p = load_planned_path_csv((dir / "p.csv").string());
  REQUIRE(p.points.size() == 3);
  CHECK(p.segment_speed_mps == std::vector<double>{1.0, 0.5});
  CHECK(p.planned_time_s() == Approx(15.0));
  std::ofstream((dir / "bad.csv").string()) << "0,0,1\n1,zero,1\n";
  CHECK_THROWS_WITH(load_planned_path_csv((dir / "bad.csv").string()), Contains("bad.csv:2") && Contains("x_m,y_m,speed_mps"));
  std::ofstream((dir / "short.csv").string()) << "0,0,1\n";
  CHECK_THROWS_WITH(load_planned_path_csv((dir / "short.csv").string()), Contains("short.csv") && Contains("at least"));
  CHECK_THROWS_WITH(load_planned_path_csv((dir / "absent.csv").string()), Contains("does not exist"));
  // a spreadsheet's byte-order mark is skipped (`aplnav sim run` checks the points against the map)
  std::ofstream((dir / "bom.csv").string()) << "\xEF\xBB\xBFx_m,y_m,speed_mps\n0,0,1\n5,0,1\n";
  CHECK(load_planned_path_csv((dir / "bom.csv").string()).points.size() == 2);
  std::ofstream((dir / "bom_data.csv").string()) << "\xEF\xBB\xBF" "0,0,1\n5,0,1\n";
  CHECK(load_planned_path_csv((dir / "bom_data.csv").string()).points.size() == 2);
}

TEST_CASE("path tracker: a corner just before a stop-and-turn corner is not cut by steering at the held lookahead point") {
  // a lattice path's end: straight at -26.6 degrees, a 36.9-degree corner, 0.22 m on a corner that the
  // step back to the goal makes a stop-and-turn one; the lookahead held at that corner must still keep
  // the chord within the corner cut of the corner before it
  const auto robot = test_robot();
  PlannedPath p;
  p.points = {{0, 0}, {0.1, 0}, {0.3, -0.1}, {0.5, -0.2}, {0.7, -0.3}, {0.9, -0.4}, {1.1, -0.5}, {1.3, -0.6},
              {1.5, -0.7}, {1.6, -0.9}, {1.6, -1.0}, {1.595, -0.959}};
  p.segment_speed_mps.assign(p.points.size() - 1, 1.0);
  const TrackerParams params = default_tracker_params(robot);
  PathTracker tracker(robot, p, params);
  REQUIRE(tracker.stop_corner()[9] == 1);
  REQUIRE(tracker.stop_corner()[8] == 0);
  const Drive d = drive(robot, p);
  CHECK(d.status == TrackerStatus::kReached);
  INFO("cross-track max " << d.max_cross_track << " m, corner cut " << params.corner_cut_m << " m");
  CHECK(d.max_cross_track <= params.corner_cut_m);
}

TEST_CASE("path tracker: leaving a stop-and-turn corner into lattice jogs, the kinematics take at most 60% of the bound") {
  // the start of a lattice path of the long property test (generated aisles, rear box, task 6): a
  // stop-and-turn corner, 0.14 m at -45 degrees, 1 m at -63.4, then back by two 18.4-degree corners. A
  // robot still turning after the first corner swings out by a third of its heading error times the
  // lookahead and, off the path, cuts the corners that follow by its offset on top; on a plant without
  // lag the corner cut (half the bound) and the rate-limited turns leave 40% of the bound for lag
  PlannedPath p;
  p.points = {{10.9513, 2.31406}, {10.95, 2.35}, {11.05, 2.25}, {11.15, 2.05}, {11.25, 1.85}, {11.35, 1.65}, {11.45, 1.45},
              {11.55, 1.25}, {11.65, 1.15}, {11.85, 1.05}, {12.05, 0.95}, {12.25, 0.85}, {12.35, 0.75}};
  p.segment_speed_mps.assign(p.points.size() - 1, 0.64);
  for (const double radius : {0.3, 0.372, 0.5}) {
    auto robot = test_robot();
    robot.footprint_radius_m = radius;
    const TrackerParams params = default_tracker_params(robot);
    const Drive d = drive(robot, p);
    CHECK(d.status == TrackerStatus::kReached);
    INFO("footprint radius " << radius << " m: cross-track max " << d.max_cross_track << " m, bound "
                             << params.cross_track_bound_m << " m");
    CHECK(d.max_cross_track <= 0.6 * params.cross_track_bound_m);
  }
}
