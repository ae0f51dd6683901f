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
  // its five right angles are stop-and-turn corners: braking, a quarter turn and speeding up again
  // cost about 3.5 s each on top of the plan
  CHECK(s.executed_time_s <= s.planned_time_s + 5 * 4.0);
  CHECK(s.cross_track_max_m <= s.cross_track_bound_m);
  CHECK(s.goal_error_m <= s.goal_tolerance_m);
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

namespace {

// our robot's URDF with a substitution, written to `dir`/robot.urdf (meshes through package://)
std::string robot_variant(const std::string& dir, const std::string& from, const std::string& to) {
  std::ifstream in(models::default_robot_urdf());
  std::string xml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto at = xml.find(from);
  REQUIRE(at != std::string::npos);
  xml.replace(at, from.size(), to);
  const std::string path = dir + "/robot.urdf";
  std::ofstream(path) << xml;
  return path;
}

}  // namespace

TEST_CASE("simulation: a robot with two casters rests on both and drives the tiny-world path") {
  const std::string dir = scratch("two_casters");
  const std::string urdf = robot_variant(
      dir, "</robot>",
      "<joint name=\"caster_front_joint\" type=\"fixed\"><parent link=\"base_link\"/><child link=\"caster_front_link\"/>"
      "<origin xyz=\"0.18 0 -0.05\" rpy=\"0 0 0\"/></joint>"
      "<link name=\"caster_front_link\"><collision><geometry><sphere radius=\"0.03\"/></geometry></collision>"
      "<inertial><mass value=\"0.1\"/><inertia ixx=\"0.00004\" ixy=\"0\" ixz=\"0\" iyy=\"0.00004\" iyz=\"0\" "
      "izz=\"0.00004\"/></inertial></link></robot>");
  Fixture f = build(std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny", urdf, "two_casters_scene");
  REQUIRE(f.robot.casters.size() == 2);
  Simulation sim(f.scene.xml_path, f.robot);
  const mjModel& m = sim.model();
  const int front = mj_name2id(&m, mjOBJ_GEOM, "robot_caster_0");
  const int back = mj_name2id(&m, mjOBJ_GEOM, "robot_caster_1");
  REQUIRE(front >= 0);
  REQUIRE(back >= 0);
  CHECK(m.geom_pos[3 * front] == Approx(0.18));
  CHECK(m.geom_pos[3 * back] == Approx(-0.20));
  // both casters have their floor contact pair: wheels 2 + casters 2 + the chassis with 7 obstacles
  CHECK(m.npair == 2 + 2 + 7);
  // at rest both casters touch the floor
  sim.reset(1.2, 4.0, 0);
  sim.step_open_loop(0, 0, 200);
  int front_contacts = 0, back_contacts = 0;
  for (int i = 0; i < sim.data().ncon; ++i) {
    const mjContact& c = sim.data().contact[i];
    front_contacts += c.geom1 == front || c.geom2 == front;
    back_contacts += c.geom1 == back || c.geom2 == back;
  }
  CHECK(front_contacts == 1);
  CHECK(back_contacts == 1);
  const RunResult r = sim.run(tiny_path(0.6));
  print(r.summary);
  CHECK(r.summary.outcome == Outcome::kReached);
  CHECK(r.summary.collisions == 0);
}

TEST_CASE("simulation: what MuJoCo refuses in a robot is reported as the URDF element it came from") {
  // a wheel inertia below MuJoCo's mjMINVAL: positive, so the URDF checks pass it, but MuJoCo refuses it
  const std::string dir = scratch("tiny_inertia");
  const std::string urdf =
      robot_variant(dir, "<mass value=\"1.0\"/>\n      <inertia ixx=\"0.0017\" ixy=\"0\" ixz=\"0\" iyy=\"0.0032\" iyz=\"0\" izz=\"0.0017\"/>",
                    "<mass value=\"1e-20\"/>\n      <inertia ixx=\"1e-22\" ixy=\"0\" ixz=\"0\" iyy=\"1e-22\" iyz=\"0\" izz=\"1e-22\"/>");
  const Fixture f = build(std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny", urdf, "tiny_inertia_scene");
  REQUIRE_THROWS_WITH(Simulation(f.scene.xml_path, f.robot),
                      Catch::Contains(urdf + ": link 'wheel_left_link' <inertial>") && Catch::Contains("MuJoCo refuses") &&
                          Catch::Contains("scene.xml, line"));
}

TEST_CASE("simulation: a visual mesh with a non-finite vertex is refused naming the URDF link and element") {
  const std::string dir = scratch("nan_visual");
  std::ofstream(dir + "/nan.obj") << "v 0 0 0\nv nan 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 3 4\nf 1 2 4\nf 2 3 4\n";
  const std::string urdf = robot_variant(dir, "package://aplnav_diffdrive/meshes/base.obj", "nan.obj");
  const World world = load_world(std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny");
  const auto robot = models::load_diffdrive_urdf(urdf);
  REQUIRE_THROWS_WITH(write_scene(world, robot, SceneOptions{}, scratch("nan_visual_scene")),
                      Catch::Contains(urdf + ": link 'base_link' <visual> 1") && Catch::Contains("not finite"));
}
