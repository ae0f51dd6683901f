// Teleoperation trials in MuJoCo on the tiny world: recording, flushing, reading back and replay.
#include "tests/sim/mujoco_warnings_fail.h"  // first: it configures Catch2 for listeners
#include "sim/teleop_trial.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>

#include "models/robot_model.h"
#include "sim/scene_builder.h"
#include "tests/test_util.h"
#include "worlds/errors.h"
#include "worlds/world.h"

using namespace aplnav;
using namespace aplnav::sim;
using aplnav::test::TempDir;
using Catch::Matchers::Contains;

namespace {

struct Tiny {
  TempDir dir;
  World world = load_world(std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny");
  models::DiffDriveRobot robot = models::load_diffdrive_urdf(models::default_robot_urdf());
  SceneInfo scene = write_scene(world, robot, SceneOptions{}, dir.file("scene"));
  TrialTask task{Vec2(1.5, 3.5), 0.0, Vec2(10.5, 3.5), 0.3};
};

// west to east above... below the central block: east, a right turn south, east, a left turn north
const char* kDrive =
    "0 twist 0.8 0\n"
    "0.5 press right\n"  // key events replace the twist
    "0.9 release right\n"
    "1.0 twist 0.8 0\n"
    "3.0 twist 0.3 0.6\n"
    "4.0 twist 0.5 -0.3\n"
    "6.0 press space\n"
    "7.0 end\n";

nlohmann::ordered_json header() {
  nlohmann::ordered_json h;
  h["participant"] = "p07";
  h["world"] = "tiny";
  return h;
}

}  // namespace

TEST_CASE("teleop trial: a scripted trial records header, commands, states at 20 Hz and the outcome") {
  Tiny t;
  Simulation sim(t.scene.xml_path, t.robot);
  ScriptSource src(parse_command_script(kDrive, "drive.txt"), KeyMapping{0.5, 1.0});
  const std::string log_path = t.dir.file("trial.jsonl");
  TrialResult r;
  {
    TrialRecorder rec(log_path);
    r = run_trial(sim, t.robot, src, t.task, TrialOptions{}, header(), &rec);
  }
  CHECK(r.outcome == "ended");
  CHECK(r.time_s == Approx(7.0));
  CHECK(r.driven_m > 2.0);

  const auto logs = read_trial_log(log_path);
  REQUIRE(logs.size() == 1);
  const TrialLog& log = logs[0];
  CHECK(log.participant() == "p07");
  CHECK(log.header["type"] == "header");
  CHECK(log.header["source"] == "script drive.txt");
  CHECK(log.header.contains("start_time"));
  CHECK(log.timestep_s() == 0.005);
  CHECK_FALSE(log.torn);
  REQUIRE(log.outcome.has_value());
  CHECK((*log.outcome)["outcome"] == "ended");
  // every change of the request is a command: twist, right pressed, released, twist x3, space
  REQUIRE(log.commands.size() == 7);
  CHECK(log.commands[0].step == 0);
  CHECK(log.commands[1].twist == Twist{0.0, -1.0});
  CHECK(log.commands[1].cause == "script line 2");
  CHECK(log.commands[1].step == 100);
  CHECK(log.commands.back().twist == Twist{0, 0});
  // states every 50 ms from 0 to the end, which is logged too
  REQUIRE(log.states.size() == 141);
  for (std::size_t i = 1; i < log.states.size(); ++i) CHECK(log.states[i].t_s - log.states[i - 1].t_s == Approx(0.05));
  CHECK(log.states.back().step == r.steps);
  CHECK(log.states.back().x_m == r.final_pose.x_m);
}

TEST_CASE("teleop trial: the wheels never exceed the robot's speed limit, whatever the script asks") {
  Tiny t;
  Simulation sim(t.scene.xml_path, t.robot);
  ScriptSource src(parse_command_script("0 twist 5 0\n3 twist 0 20\n4 end\n", "fast.txt"), KeyMapping{});
  TrialRecorder rec(t.dir.file("fast.jsonl"));
  run_trial(sim, t.robot, src, t.task, TrialOptions{}, header(), &rec);
  rec.flush();
  std::ifstream in(t.dir.file("fast.jsonl"));
  std::string line;
  double fastest = 0;
  while (std::getline(in, line)) {
    const auto j = nlohmann::json::parse(line);
    if (j["type"] != "state") continue;
    fastest = std::max({fastest, std::abs(j["wheel_left_radps"].get<double>()), std::abs(j["wheel_right_radps"].get<double>())});
  }
  CHECK(fastest > 0.9 * t.robot.wheel_speed_limit_radps);
  CHECK(fastest <= 1.02 * t.robot.wheel_speed_limit_radps);
}

TEST_CASE("teleop trial: replay from the command stream reproduces the recorded states exactly") {
  Tiny t;
  Simulation sim(t.scene.xml_path, t.robot);
  ScriptSource src(parse_command_script(kDrive, "drive.txt"), KeyMapping{0.5, 1.0});
  {
    TrialRecorder rec(t.dir.file("trial.jsonl"));
    run_trial(sim, t.robot, src, t.task, TrialOptions{}, header(), &rec);
  }
  const TrialLog log = read_trial(t.dir.file("trial.jsonl"));
  Simulation again(t.scene.xml_path, t.robot);
  const ReplayResult r = replay_trial(again, t.robot, log);
  CHECK(r.steps == 1400);
  CHECK(r.position_error_m < 0.01);
  CHECK(r.position_error_m == 0.0);  // deterministic: bit for bit
  REQUIRE(r.states.size() == log.states.size());
  for (std::size_t i = 0; i < r.states.size(); ++i) {
    CHECK(r.states[i].x_m == log.states[i].x_m);
    CHECK(r.states[i].y_m == log.states[i].y_m);
  }
}

TEST_CASE("teleop trial: the log on disk never lags the simulation by more than the flush period") {
  Tiny t;
  Simulation sim(t.scene.xml_path, t.robot);
  ScriptSource src(parse_command_script("0 twist 0.5 0\n3 end\n", "s.txt"), KeyMapping{});
  const std::string path = t.dir.file("live.jsonl");
  TrialRecorder rec(path);
  double worst_lag = 0;
  int checks = 0;
  // what a kill -9 at this step would leave: the file as it is on disk now
  auto observer = [&](const TrialFrame& f) {
    if (f.step == 0 || f.step % 37 != 0) return true;  // step 0: its state comes next
    std::ifstream in(path);
    std::string line, last_state;
    while (std::getline(in, line)) {
      if (line.find("\"type\":\"state\"") != std::string::npos) last_state = line;
    }
    const double on_disk = last_state.empty() ? -1 : nlohmann::json::parse(last_state)["t_s"].get<double>();
    worst_lag = std::max(worst_lag, f.t_s - on_disk);
    ++checks;
    return true;
  };
  run_trial(sim, t.robot, src, t.task, TrialOptions{}, header(), &rec, observer);
  CHECK(checks > 10);
  CHECK(worst_lag <= 0.1 + 0.05 + 1e-9);  // flush period plus one state period, far below 0.5 s
}

TEST_CASE("teleop trial: a background recorder writes the same log, handing over every line at each flush") {
  Tiny t;
  const auto record = [&](const std::string& name, bool background) {
    Simulation sim(t.scene.xml_path, t.robot);
    ScriptSource src(parse_command_script(kDrive, "drive.txt"), KeyMapping{0.5, 1.0});
    const std::string path = t.dir.file(name);
    TrialRecorder rec(path, background);
    double worst_lag = 0;
    // what a kill -9 would leave once the writer has caught up with the last flush
    auto observer = [&](const TrialFrame& f) {
      if (f.step == 0 || f.step % 37 != 0) return true;
      rec.wait_written();
      std::ifstream in(path);
      std::string line, last_state;
      while (std::getline(in, line)) {
        if (line.find("\"type\":\"state\"") != std::string::npos) last_state = line;
      }
      const double on_disk = last_state.empty() ? -1 : nlohmann::json::parse(last_state)["t_s"].get<double>();
      worst_lag = std::max(worst_lag, f.t_s - on_disk);
      return true;
    };
    run_trial(sim, t.robot, src, t.task, TrialOptions{}, header(), &rec, observer);
    rec.close();
    rec.close();  // a second close does nothing
    CHECK(worst_lag <= 0.1 + 0.05 + 1e-9);
    // the text without the start time, which differs
    std::ifstream in(path);
    std::string line, text;
    while (std::getline(in, line)) {
      auto j = nlohmann::ordered_json::parse(line);
      j.erase("start_time");
      text += j.dump() + "\n";
    }
    return text;
  };
  const std::string direct = record("direct.jsonl", false);
  const std::string background = record("background.jsonl", true);
  CHECK(direct.size() > 1000);
  CHECK(background == direct);
}

TEST_CASE("teleop trial: a recorder reports a failed write, directly and from its background thread") {
  if (!std::ifstream("/dev/full")) return;  // Linux's always-full device
  {
    TrialRecorder rec("/dev/full");
    rec.write(header());
    REQUIRE_THROWS_WITH(rec.flush(), Contains("failed writing trial log '/dev/full'"));
  }
  TrialRecorder rec("/dev/full", true);
  rec.write(header());
  rec.flush();  // handed over; the writer finds the device full
  REQUIRE_THROWS_WITH(rec.wait_written(), Contains("failed writing trial log '/dev/full'"));
  REQUIRE_THROWS_WITH(rec.flush(), Contains("failed writing trial log"));
  REQUIRE_THROWS_WITH(rec.close(), Contains("failed writing trial log"));
  CHECK_NOTHROW(rec.close());
}

TEST_CASE("teleop trial: reaching the goal ends the trial with the time to goal") {
  Tiny t;
  Simulation sim(t.scene.xml_path, t.robot);
  TrialTask task{Vec2(1.5, 3.5), 0.0, Vec2(3.5, 3.5), 0.3};
  ScriptSource src(parse_command_script("0 twist 0.5 0\n30 end\n", "s.txt"), KeyMapping{});
  const TrialResult r = run_trial(sim, t.robot, src, task, TrialOptions{}, header(), nullptr);
  CHECK(r.outcome == "reached");
  CHECK(r.distance_to_goal_m <= 0.3);
  CHECK(r.time_to_goal_s > 3.0);
  CHECK(r.time_to_goal_s < 5.0);
}

TEST_CASE("teleop log: a torn last line is dropped, trials append, malformed lines elsewhere name their line") {
  Tiny t;
  const std::string path = t.dir.file("two.jsonl");
  for (int i = 0; i < 2; ++i) {
    Simulation sim(t.scene.xml_path, t.robot);
    ScriptSource src(parse_command_script("0 twist 0.5 0\n1 end\n", "s.txt"), KeyMapping{});
    TrialRecorder rec(path);
    run_trial(sim, t.robot, src, t.task, TrialOptions{}, header(), &rec);
  }
  CHECK(read_trial_log(path).size() == 2);

  // torn: the last line cut in the middle (as a kill during a write would leave it)
  std::string text = aplnav::test::read_file(path);
  const std::string torn = text.substr(0, text.size() - 40);
  t.dir.write("torn.jsonl", torn);
  const auto logs = read_trial_log(t.dir.file("torn.jsonl"));
  REQUIRE(logs.size() == 2);
  CHECK(logs[1].torn);
  CHECK_FALSE(logs[1].outcome.has_value());
  CHECK_FALSE(logs[0].torn);

  // a third trial appended after the torn line starts on a line of its own
  {
    Simulation sim(t.scene.xml_path, t.robot);
    ScriptSource src(parse_command_script("0 twist 0.5 0\n1 end\n", "s.txt"), KeyMapping{});
    TrialRecorder rec(t.dir.file("torn.jsonl"));
    run_trial(sim, t.robot, src, t.task, TrialOptions{}, header(), &rec);
  }
  const auto three = read_trial_log(t.dir.file("torn.jsonl"));
  REQUIRE(three.size() == 3);
  CHECK(three[1].torn);
  CHECK(three[2].outcome.has_value());
  CHECK(read_trial(t.dir.file("torn.jsonl"), 0).line == three[2].line);
  CHECK_THROWS_WITH(read_trial(t.dir.file("torn.jsonl"), 4), Contains("holds 3 trial(s)"));

  // a broken line in the middle of a trial is an error with its line number
  const auto lines_end = text.find('\n', text.find('\n') + 1);  // end of line 2
  std::string broken = text;
  broken.insert(lines_end + 1, "{not json\n");
  t.dir.write("broken.jsonl", broken);
  CHECK_THROWS_WITH(read_trial_log(t.dir.file("broken.jsonl")), Contains("broken.jsonl:3") && Contains("not a JSON object"));
  t.dir.write("orphan.jsonl", "{\"type\":\"state\",\"step\":0}\n");
  CHECK_THROWS_WITH(read_trial_log(t.dir.file("orphan.jsonl")), Contains("orphan.jsonl:1") && Contains("before the first header"));
  CHECK_THROWS_WITH(read_trial_log(t.dir.file("missing.jsonl")), Contains("missing.jsonl"));
}
