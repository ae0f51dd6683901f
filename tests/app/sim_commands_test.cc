// `aplnav sim` end to end: planner paths on the facility and the tiny world driven in MuJoCo, run as a
// user runs them (app/sim_commands.cc; the test lives with sim/ whose behaviour it checks).
#include <catch2/catch.hpp>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "sim/simulation.h"
#include "tests/test_util.h"

using aplnav::test::aplnav_binary;
using aplnav::test::run;
using aplnav::test::TempDir;
using Catch::Matchers::Contains;

namespace {

nlohmann::json json_of(const std::string& output) {
  const auto brace = output.find('{');
  REQUIRE(brace != std::string::npos);
  return nlohmann::json::parse(output.substr(brace));
}

// goal (within the tolerance of the goal asked for), no collision, cross-track within the tracker's
// bound (issue 15), time within 40% (the stop-and-turn corners cost time the plan does not count:
// 1.27 measured on the facility task), half-speed segments no faster than planned and at most 60%
// slower (corners lie on them too)
void check_run(const nlohmann::json& j, double robot_radius_m) {
  const auto& s = j["summary"];
  CHECK(s["outcome"] == "reached");
  CHECK(s["collisions"] == 0);
  CHECK(s["executed_time_s"].get<double>() <= 1.4 * s["planned_time_s"].get<double>());
  CHECK(s["executed_time_s"].get<double>() >= 0.85 * s["planned_time_s"].get<double>());
  CHECK(s["cross_track_max_m"].get<double>() <= 0.2 * robot_radius_m + 1e-3);
  CHECK(j["goal_error_requested_m"].get<double>() <= j["goal_tolerance_m"].get<double>());
  CHECK(j["clearance_m"].get<double>() >= robot_radius_m);
  CHECK(s["mujoco_warnings"].empty());
  CHECK(j["mujoco_messages"].empty());
  REQUIRE(j["half_speed_planned_s"].get<double>() > 0);  // the task crosses a speed limit
  CHECK(j["half_speed_executed_s"].get<double>() >= 0.9 * j["half_speed_planned_s"].get<double>());
  CHECK(j["half_speed_executed_s"].get<double>() <= 1.6 * j["half_speed_planned_s"].get<double>());
}

}  // namespace

TEST_CASE("aplnav sim run: a facility task with the initial specification is driven to its goal on plan") {
  TempDir dir;
  const auto r = run(aplnav_binary() + " sim run --from storage_a --to dock_1 --json -o " + dir.file("traj.csv"));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const auto j = json_of(r.output);
  CHECK(j["world"] == "facility");
  CHECK(j["robot"] == "aplnav_diffdrive");
  check_run(j, 0.28);
  // the trajectory: a header and samples every 20 ms that end at the goal
  const auto traj = aplnav::sim::read_trajectory_csv(dir.file("traj.csv"));
  REQUIRE(traj.size() > 100);
  CHECK(traj.back().t_s == Approx(j["summary"]["executed_time_s"].get<double>()).margin(0.01));
  CHECK(aplnav::test::read_file(dir.file("traj.csv")).rfind("t_s,x_m,y_m,theta_rad,v_mps,omega_radps,"
                                                           "wheel_left_radps,wheel_right_radps,path_index,"
                                                           "cross_track_m\n", 0) == 0);
}

TEST_CASE("aplnav sim run: the TurtleBot3 Burger drives a tiny-world task with the initial specification") {
  const std::string burger = aplnav::test::shared_data_dir() + "/robots/turtlebot3_burger";
  if (aplnav::test::shared_data_dir().empty()) {
    WARN("shared data absent");
    return;
  }
  const auto r = run(aplnav_binary() + " sim run --world " + APLNAV_SOURCE_DIR + "/worlds/tiny --from west --to east" +
                     " --robot " + burger + "/urdf/turtlebot3_burger.urdf --package turtlebot3_description=" + burger +
                     " --wheel-speed-limit 6.67 --max-accel 0.5 --json");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const auto j = json_of(r.output);
  CHECK(j["robot"] == "turtlebot3_burger");
  check_run(j, 0.124);
}

TEST_CASE("aplnav sim run --path: a given path is driven without planning") {
  TempDir dir;
  dir.write("p.csv", "1.2,4.0,1.0\n2.5,1.6,1.0\n9.0,1.6,1.0\n10.8,3.0,0\n");
  const auto r = run(aplnav_binary() + " sim run --world " + APLNAV_SOURCE_DIR + "/worlds/tiny --path " + dir.file("p.csv") +
                     " --json");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const auto j = json_of(r.output);
  CHECK(j["summary"]["outcome"] == "reached");
  CHECK(j["summary"]["path_length_m"].get<double>() == Approx(std::hypot(1.3, 2.4) + 6.5 + std::hypot(1.8, 1.4)));
  const auto both = run(aplnav_binary() + " sim run --path " + dir.file("p.csv") + " --from storage_a --to dock_1");
  CHECK(both.exit_code == 2);
  CHECK_THAT(both.output, Contains("either --from and --to") && Contains("--path"));
}

TEST_CASE("aplnav sim batch: every task of the tiny world is reached and summarised") {
  const auto r = run(aplnav_binary() + " sim batch --world " + APLNAV_SOURCE_DIR + "/worlds/tiny -j 2");
  INFO(r.output);
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.output, Contains("6 tasks") && Contains("reached 6 of 6 (6 without collision)") &&
                           Contains("west->east") && Contains("time ratio executed/planned"));
}

TEST_CASE("aplnav sim batch: each task runs between its areas' points of interest, as sim run drives it") {
  const std::string tiny = std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny";
  const auto b = run(aplnav_binary() + " sim batch --json --world " + tiny + " -j 2");
  INFO(b.output);
  REQUIRE(b.exit_code == 0);
  const auto bj = json_of(b.output);
  for (const auto& t : bj["runs"]) {
    const std::string task = t["task"];
    const auto arrow = task.find("->");
    REQUIRE(arrow != std::string::npos);
    const auto r = run(aplnav_binary() + " sim run --json --world " + tiny + " --from " + task.substr(0, arrow) +
                       " --to " + task.substr(arrow + 2));
    INFO(task << "\n" << r.output);
    REQUIRE(r.exit_code == 0);
    const auto rj = json_of(r.output);
    // the same path, legs to the requested points included, judged at the goal area's point
    CHECK(t["planned_time_s"].get<double>() == Approx(rj["summary"]["planned_time_s"].get<double>()).epsilon(1e-12));
    CHECK(t["path_length_m"].get<double>() == Approx(rj["summary"]["path_length_m"].get<double>()).epsilon(1e-12));
    CHECK(t["goal_error_m"].get<double>() <= rj["goal_tolerance_m"].get<double>());
  }
}

TEST_CASE("aplnav sim scene: the MJCF opens in MuJoCo's own compiler") {
  TempDir dir;
  const auto r = run(aplnav_binary() + " sim scene --scene-dir " + dir.file("scene"));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.output, Contains("49 obstacle boxes") && Contains("scene.xml"));
  if (run("command -v mujoco-compile").exit_code != 0) {
    WARN("mujoco-compile (Debian libmujoco-samples) absent: not checked with MuJoCo's tool");
    return;
  }
  const auto c = run("mujoco-compile " + dir.file("scene/scene.xml") + " " + dir.file("scene.mjb"));
  INFO(c.output);
  CHECK(c.exit_code == 0);
  CHECK(std::filesystem::file_size(dir.file("scene.mjb")) > 0);
}

TEST_CASE("aplnav sim: bad input exits 2 with a clear error") {
  auto r = run(aplnav_binary() + " sim run --from storage_a --to nowhere");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("aplnav: error:") && Contains("no area 'nowhere'"));
  r = run(aplnav_binary() + " sim run --from storage_a --to dock_1 --weights final:session.jsonl");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("session log session.jsonl") && Contains("cannot be read"));
  r = run(aplnav_binary() + " sim run --from storage_a --to dock_1 --robot /nonexistent.urdf");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("/nonexistent.urdf"));
  r = run(aplnav_binary() + " sim run --from storage_a --to dock_1 --v-max 5");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("top speed"));
}

TEST_CASE("aplnav sim run: a zero timestep, a path off the map and a negative wheel limit exit 2 naming them") {
  const std::string tiny = std::string(" --world ") + APLNAV_SOURCE_DIR + "/worlds/tiny --rules none";
  // a zero timestep stepped forever before; a huge one ran and failed as a drive
  for (const char* dt : {"0", "-1", "10"}) {
    const auto r = run(aplnav_binary() + " sim run" + tiny + " --from west --to east --timestep " + dt);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.output, Contains("aplnav: error: --timestep") && Contains("lies outside 1e-05..0.05 s"));
  }
  auto r = run(aplnav_binary() + " sim run" + tiny + " --from west --to east --wheel-speed-limit -1");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("--wheel-speed-limit -1"));
  r = run(aplnav_binary() + " sim run" + tiny + " --from west --to east --max-accel inf");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("--max-accel must be positive"));
  // a path to a point off the map, or through nan, was driven and failed as a drive
  TempDir dir;
  const std::string off = dir.write("off.csv", "1.5,3.5,1\n50,50,1\n");
  r = run(aplnav_binary() + " sim run" + tiny + " --path " + off);
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains(off + ": point 2 (50, 50) lies off the map, which spans x 0..12, y 0..8 m"));
  const std::string nan = dir.write("nan.csv", "1.5,3.5,1\nnan,2.5,1\n");
  r = run(aplnav_binary() + " sim run" + tiny + " --path " + nan);
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains(nan + ": point 2 (nan, 2.5) is not a pair of finite numbers"));
  r = run(aplnav_binary() + " sim run" + tiny + " --path " + dir.path().string());
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("--path file '" + dir.path().string() + "' is a folder"));
}

TEST_CASE("aplnav sim run --weights final:LOG drives the final specification of a learning session") {
  TempDir dir;
  const std::string tiny = std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny";
  const auto learn = run(aplnav_binary() + " learn --world " + tiny + " --user sim --iterations 4 --seed 5 --log " +
                         dir.file("s.jsonl"));
  INFO(learn.output);
  REQUIRE(learn.exit_code == 0);

  // the same w_final as a weights file, planned by aplnav plan: the path sim drives must be that one
  nlohmann::json header, final_record;
  {
    std::istringstream lines(aplnav::test::read_file(dir.file("s.jsonl")));
    std::string line;
    while (std::getline(lines, line)) {
      const auto j = nlohmann::json::parse(line);
      if (j["type"] == "session") header = j;
      if (j["type"] == "final") final_record = j;
    }
  }
  REQUIRE(final_record.contains("w_final"));
  nlohmann::json weights = nlohmann::json::object();
  for (std::size_t k = 0; k < header["constraints"].size(); ++k) {
    weights[header["constraints"][k]["id"].get<std::string>()] = final_record["w_final"][k];
  }
  dir.write("w.json", nlohmann::json({{"weights", weights}}).dump());
  const auto plan = run(aplnav_binary() + " plan --world " + tiny + " --rules " + tiny + "/rules.yaml --from west --to east --json --weights " +
                        dir.file("w.json"));
  INFO(plan.output);
  REQUIRE(plan.exit_code == 0);
  const auto planned = json_of(plan.output);

  const auto r = run(aplnav_binary() + " sim run --from west --to east --json --weights final:" + dir.file("s.jsonl") +
                     " -o " + dir.file("traj.csv"));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const auto j = json_of(r.output);
  CHECK(j["world"] == "tiny");
  CHECK(j["summary"]["outcome"] == "reached");
  CHECK(j["lattice_planned_time_s"].get<double>() == Approx(planned["time_s"].get<double>()).epsilon(1e-9));

  // an unfinished session and another world are refused
  const std::string header_only = aplnav::test::read_file(dir.file("s.jsonl")).substr(0, aplnav::test::read_file(dir.file("s.jsonl")).find('\n') + 1);
  dir.write("cut.jsonl", header_only);
  auto bad = run(aplnav_binary() + " sim run --from west --to east --weights final:" + dir.file("cut.jsonl"));
  CHECK(bad.exit_code == 2);
  CHECK_THAT(bad.output, Contains("has no final record"));
  bad = run(aplnav_binary() + " sim run --world " + std::string(APLNAV_SOURCE_DIR) + "/worlds/facility --from west --to east --weights final:" +
            dir.file("s.jsonl"));
  CHECK(bad.exit_code == 2);
  CHECK_THAT(bad.output, Contains("was learned on world"));
}
