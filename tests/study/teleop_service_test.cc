// The study's teleoperation service on the tiny world: trials driven by key events from another thread
// in real time, recorded in the format of `aplnav teleop --record` and replayed bit for bit; the idle
// timeout, the cap, malformed and late events, stopping mid-trial, and rule compliance. The tests wait
// on conditions (a trial's end, a step reached); the guards on those waits are far beyond what any run
// needs and only keep a broken build from hanging.
#include "tests/sim/mujoco_warnings_fail.h"  // first: it configures Catch2 for listeners
#include "study/teleop_service.h"

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "render/planner_drawing.h"
#include "sim/scene_builder.h"
#include "sim/simulation.h"
#include "tests/study/tiny_study.h"
#include "tests/test_util.h"
#include "worlds/errors.h"

using namespace aplnav;
using namespace aplnav::study;
using aplnav::study::testing::tiny_base;
using aplnav::test::TempDir;
using Catch::Matchers::Contains;
using nlohmann::json;

namespace {

constexpr std::chrono::seconds kGuard{120};

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

const planner::Scenario& tiny_with_rules() {
  static const planner::Scenario s = tiny_base().with_rules(
      read_text(std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny/rules.yaml"), "tiny rules");
  return s;
}

TeleopServiceOptions options(const TempDir& dir) {
  TeleopServiceOptions o;
  o.folder = dir.file("trials");
  o.keys.v_mps = 1.0;
  o.idle_timeout_s = 600;  // no abandonment but where a test asks for it
  return o;
}

// east along the lower lane of the two-way road above the block: a straight line, 2.5 m
TeleopStart straight(const std::string& participant, const planner::Scenario& scenario = tiny_with_rules()) {
  TeleopStart s;
  s.participant = participant;
  s.kind = "main";
  s.scenario = &scenario;
  s.from = "1.5,6.0";
  s.to = "4.0,6.0";
  return s;
}

json key(int trial, const std::string& name, const std::string& action) {
  return {{"trial", trial}, {"key", name}, {"action", action}};
}

// waits (polling the state, a sign of life) until the trial has taken `steps` steps; false if it
// ended before or the guard ran out. Throws nothing (a page thread calls it).
bool wait_for_step(TeleopService& service, const std::string& participant, long steps) {
  const auto until = std::chrono::steady_clock::now() + kGuard;
  while (std::chrono::steady_clock::now() < until) {
    const TeleopReply r = service.state(participant);
    if (r.body["step"].get<long>() >= steps) return true;
    if (!r.body["outcome"].is_null()) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

// the scene a trial of the tiny world with these rules ran in, for replay
struct ReplayScene {
  TempDir dir;
  sim::SceneInfo scene;
  explicit ReplayScene(const planner::Scenario& sc, const models::DiffDriveRobot& robot) {
    sim::SceneOptions so;
    so.overlays = render::rule_floor_overlays(sc.rules());
    scene = sim::write_scene(sc.world(), robot, so, dir.file("scene"));
  }
};

}  // namespace

TEST_CASE("teleop service: a trial driven from another thread reaches the goal and replays bit for bit") {
  TempDir dir;
  TeleopService service(options(dir));
  const TeleopReply started = service.start(straight(" P001", tiny_with_rules()));
  CHECK(started.status == 400);  // ids come normalised from the API
  const TeleopReply s = service.start(straight("P001"));
  REQUIRE(s.status == 201);
  CHECK(s.body["trial"] == 1);
  CHECK(s.body["kind"] == "main");
  const std::string file = s.body["file"];
  CHECK(std::filesystem::path(file).filename() == "P001-main-1.jsonl");
  CHECK(s.body["goal"] == json::array({4.0, 6.0}));
  CHECK(service.running() == 1);
  // a second start while it runs: refused
  const TeleopReply again = service.start(straight("P001"));
  CHECK(again.status == 409);
  CHECK_THAT(again.body["error"].get<std::string>(), Contains("is running"));

  // the page: once the robot stands at the start, press forward, then poll the state with the trail
  // since the last poll, until the outcome
  std::vector<std::array<double, 2>> trail;
  json last;
  std::thread page([&] {
    CHECK(wait_for_step(service, "P001", 1));
    CHECK(service.key("P001", key(1, "ArrowUp", "press")).status == 200);
    const auto until = std::chrono::steady_clock::now() + kGuard;
    while (std::chrono::steady_clock::now() < until) {
      // (CHECK, not REQUIRE: an exception must not leave this thread)
      const TeleopReply r = service.state("P001", static_cast<long>(trail.size()));
      CHECK(r.status == 200);
      CHECK(r.body["trail_from"].get<std::size_t>() == trail.size());
      for (const auto& p : r.body["trail"]) trail.push_back({p[0].get<double>(), p[1].get<double>()});
      last = r.body;
      if (!r.body["outcome"].is_null()) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(25));  // 40 Hz
    }
  });
  page.join();
  REQUIRE(service.wait_until_ended("P001", kGuard));
  CHECK(last["outcome"] == "reached");
  CHECK_FALSE(last["running"].get<bool>());
  CHECK(last["distance_to_goal_m"].get<double>() <= 0.3);
  CHECK(last["collisions"] == 0);
  CHECK(last["time_to_goal_s"].get<double>() == last["t_s"].get<double>());
  CHECK(last["trail_length"].get<std::size_t>() == trail.size());
  CHECK(service.running() == 0);
  // the key after the end: refused
  const TeleopReply late = service.key("P001", key(1, "up", "release"));
  CHECK(late.status == 409);
  CHECK_THAT(late.body["error"].get<std::string>(), Contains("has ended (reached)"));
  CHECK(service.end("P001").status == 409);
  const auto stats = service.stats("P001");
  REQUIRE(stats.has_value());
  CHECK(stats->outcome == "reached");
  CHECK(stats->latencies_s.size() == 1);

  // the log: as `aplnav teleop --record` writes it, with the participant and the trial kind
  const sim::TrialLog log = sim::read_trial(file);
  CHECK(log.participant() == "P001");
  CHECK(log.header["trial_kind"] == "main");
  CHECK(log.header["trial_number"] == 1);
  CHECK(log.header["world"] == "tiny");
  CHECK(log.header["source"] == "remote keys");
  CHECK(log.header["real_time"] == true);
  CHECK(log.header["task"]["from"] == "1.5,6.0");
  const std::string rules_file = log.header["rules"];
  CHECK(std::filesystem::path(rules_file).filename() == "P001-main-1.rules.yaml");
  CHECK(read_text(rules_file) == tiny_with_rules().rules_yaml());
  CHECK(log.header["v_max_mps"] == 1.0);
  REQUIRE(log.outcome.has_value());
  CHECK((*log.outcome)["outcome"] == "reached");
  CHECK_FALSE(log.torn);
  REQUIRE(log.commands.size() == 2);  // standing still at the start, then forward
  CHECK(log.commands[1].twist == sim::Twist{1.0, 0.0});
  CHECK(log.commands[1].cause == "key up pressed");
  // the page's trail is the recorded states' positions (every 0.05 s and the last)
  REQUIRE(trail.size() == log.states.size());
  for (std::size_t i = 0; i < trail.size(); ++i) {
    CHECK(trail[i][0] == log.states[i].x_m);
    CHECK(trail[i][1] == log.states[i].y_m);
  }

  // replay: every recorded state bit for bit
  ReplayScene rs(tiny_with_rules(), service.robot());
  sim::Simulation simulation(rs.scene.xml_path, service.robot());
  const sim::ReplayResult r = sim::replay_trial(simulation, service.robot(), log);
  REQUIRE(r.states.size() == log.states.size());
  for (std::size_t i = 0; i < r.states.size(); ++i) {
    REQUIRE(r.states[i].x_m == log.states[i].x_m);
    REQUIRE(r.states[i].y_m == log.states[i].y_m);
    REQUIRE(r.states[i].theta_rad == log.states[i].theta_rad);
  }
  CHECK(r.position_error_m == 0.0);

  // the commands read it: replay within 1 cm (exactly), analysis with the participant's rules
  const auto replayed = aplnav::test::run(aplnav::test::aplnav_binary() + " teleop replay --json '" + file + "'");
  INFO(replayed.output);
  CHECK(replayed.exit_code == 0);
  const json rj = json::parse(replayed.output.substr(replayed.output.find('{')));
  CHECK(rj["participant"] == "P001");
  CHECK(rj["position_error_m"] == 0.0);
  const auto analysed = aplnav::test::run(aplnav::test::aplnav_binary() + " teleop analyze --json '" + file + "'");
  INFO(analysed.output);
  CHECK(analysed.exit_code == 0);
  const json aj = json::parse(analysed.output.substr(analysed.output.find('{')));
  CHECK(aj.dump().find("north_road") != std::string::npos);

  // rule compliance: along the eastbound lane of the two-way road, no rule broken; the planner's
  // path for the same task under the initial specification breaks none either
  const TrialCompliance c = trial_compliance(log, tiny_with_rules(), tiny_with_rules().weights("initial"));
  CHECK(c.driven.reached);
  REQUIRE(c.driven.zones.size() == 4);
  CHECK(c.driven.zones[1].id == "north_road");
  CHECK(c.driven.zones[1].distance_along_m > 1.0);
  CHECK(c.driven.zones[1].distance_against_m == 0.0);
  for (const auto& z : c.planned.zones) CHECK(z.distance_against_m == 0.0);
  REQUIRE_THROWS_WITH(trial_compliance(sim::TrialLog{}, tiny_with_rules(), tiny_with_rules().weights("initial")),
                      Contains("recorded no state"));
  const auto cj = compliance_json(c);
  CHECK(cj["driven"]["reached"] == true);
  CHECK(cj["driven"]["zones"]["north_road"]["kind"] == "two_way_road");
  CHECK(cj["planned"]["zones"].size() == 4);

  // another trial for the same participant gets the next number
  const TeleopReply next = service.start(straight("P001"));
  REQUIRE(next.status == 201);
  CHECK(next.body["trial"] == 2);
  CHECK(service.key("P001", key(1, "up", "press")).status == 409);  // the old trial's number
  CHECK(service.end("P001").status == 200);
  REQUIRE(service.wait_until_ended("P001", kGuard));
  CHECK(service.state("P001").body["outcome"] == "ended");
}

TEST_CASE("teleop service: a lost connection ends the trial as abandoned, recorded, and a new trial may start") {
  TempDir dir;
  TeleopServiceOptions o = options(dir);
  o.idle_timeout_s = 0.2;
  TeleopService service(o);
  TeleopStart st = straight("P002", tiny_base());  // no rules: the header says so
  st.kind = "training";
  const TeleopReply s = service.start(st);
  REQUIRE(s.status == 201);
  // nothing is sent and nothing polled: waiting here is no sign of life
  REQUIRE(service.wait_until_ended("P002", kGuard));
  const TeleopReply r = service.state("P002");
  CHECK(r.body["outcome"] == "abandoned");
  CHECK(r.body["running"] == false);
  const sim::TrialLog log = sim::read_trial(s.body["file"].get<std::string>());
  CHECK(log.header["trial_kind"] == "training");
  CHECK(log.header["rules"] == "none");
  REQUIRE(log.outcome.has_value());
  CHECK((*log.outcome)["outcome"] == "abandoned");
  CHECK(log.states.size() >= 2);  // the start and the end
  CHECK(service.key("P002", key(1, "w", "press")).status == 409);

  const TeleopReply again = service.start(st);
  REQUIRE(again.status == 201);
  CHECK(again.body["trial"] == 2);
  CHECK(std::filesystem::path(again.body["file"].get<std::string>()).filename() == "P002-training-2.jsonl");
}

TEST_CASE("teleop service: concurrent trials are capped, with a clear answer when full") {
  TempDir dir;
  TeleopServiceOptions o = options(dir);
  o.max_concurrent = 2;
  TeleopService service(o);
  REQUIRE(service.start(straight("A")).status == 201);
  REQUIRE(service.start(straight("B")).status == 201);
  const TeleopReply full = service.start(straight("C"));
  CHECK(full.status == 503);
  CHECK_THAT(full.body["error"].get<std::string>(), Contains("full"));
  CHECK_THAT(full.body["error"].get<std::string>(), Contains("try again in a moment"));
  CHECK(full.body["retry_after_s"] == 5.0);
  CHECK(service.state("C").status == 404);
  CHECK(service.running() == 2);
  // one ends: a place is free
  CHECK(service.key("A", key(1, "end", "press")).status == 200);
  REQUIRE(service.wait_until_ended("A", kGuard));
  CHECK(service.state("A").body["outcome"] == "ended");
  REQUIRE(service.start(straight("C")).status == 201);
  CHECK(service.running() == 2);
}

TEST_CASE("teleop service: malformed key events are refused with what is wrong") {
  TempDir dir;
  TeleopService service(options(dir));
  // before any trial: a well-formed event has no trial to go to
  CHECK(service.key("P3", key(1, "up", "press")).status == 404);
  CHECK(service.state("P3").status == 404);
  CHECK(service.end("P3").status == 404);
  REQUIRE(service.start(straight("P3")).status == 201);
  const auto refused = [&](const json& event, const std::string& text) {
    const TeleopReply r = service.key("P3", event);
    CHECK(r.status == 400);
    CHECK_THAT(r.body["error"].get<std::string>(), Contains(text));
  };
  refused(json::array({1, "up"}), "a JSON object");
  refused("up", "a JSON object");
  refused({{"trial", 1}, {"key", "up"}, {"action", "press"}, {"when", 3}}, "unknown field \"when\"");
  refused({{"key", "up"}, {"action", "press"}}, "\"trial\" must be the trial's number");
  refused({{"trial", "1"}, {"key", "up"}, {"action", "press"}}, "\"trial\" must be the trial's number");
  refused({{"trial", 1.5}, {"key", "up"}, {"action", "press"}}, "\"trial\" must be the trial's number");
  refused({{"trial", 1}, {"action", "press"}}, "\"key\" must be a key name");
  refused({{"trial", 1}, {"key", 38}, {"action", "press"}}, "\"key\" must be a key name");
  refused(key(1, "q", "press"), "unknown key 'q'");
  refused(key(1, "up", "hold"), "\"action\" must be \"press\" or \"release\"");
  refused({{"trial", 1}, {"key", "up"}}, "\"action\" must be \"press\" or \"release\"");
  // a well-formed event for another trial
  const TeleopReply other = service.key("P3", key(7, "up", "press"));
  CHECK(other.status == 409);
  CHECK_THAT(other.body["error"].get<std::string>(), Contains("not your current trial (1)"));
  // bad starts
  TeleopStart bad = straight("P4");
  bad.kind = "practice";
  CHECK_THAT(service.start(bad).body["error"].get<std::string>(), Contains("neither \"training\" nor \"main\""));
  bad = straight("P4");
  bad.from = "5.5,4.0";  // inside the block
  const TeleopReply in_block = service.start(bad);
  CHECK(in_block.status == 400);
  CHECK_THAT(in_block.body["error"].get<std::string>(), Contains("start"));
  bad = straight("P4");
  bad.to = "nowhere";
  CHECK(service.start(bad).status == 400);
  CHECK(service.running() == 1);  // the refused starts took no place
  CHECK_FALSE(std::filesystem::exists(dir.file("trials/P4-main-1.jsonl")));
  REQUIRE_THROWS_WITH(
      [&] {
        TeleopServiceOptions o = options(dir);
        o.max_concurrent = 0;
        TeleopService s(o);
      }(),
      Contains("max_concurrent must be at least 1"));
}

TEST_CASE("teleop service: stopping the service mid-trial leaves a complete, replayable log") {
  TempDir dir;
  std::string file;
  models::DiffDriveRobot robot;
  {
    TeleopService service(options(dir));
    robot = service.robot();
    const TeleopReply s = service.start(straight("P5"));
    REQUIRE(s.status == 201);
    file = s.body["file"];
    REQUIRE(service.key("P5", key(1, "d", "press")).status == 200);  // turn on the spot
    REQUIRE(wait_for_step(service, "P5", 100));
    service.stop();
    CHECK(service.state("P5").body["outcome"] == "stopped");
    const TeleopReply after = service.start(straight("P6"));
    CHECK(after.status == 503);
    CHECK_THAT(after.body["error"].get<std::string>(), Contains("shutting down"));
  }
  const sim::TrialLog log = sim::read_trial(file);
  REQUIRE(log.outcome.has_value());
  CHECK((*log.outcome)["outcome"] == "stopped");
  CHECK((*log.outcome)["step"].get<long>() >= 100);
  CHECK_FALSE(log.torn);
  ReplayScene rs(tiny_with_rules(), robot);
  sim::Simulation simulation(rs.scene.xml_path, robot);
  const sim::ReplayResult r = sim::replay_trial(simulation, robot, log);
  CHECK(r.steps == (*log.outcome)["step"].get<long>());
  CHECK(r.position_error_m == 0.0);
  CHECK(r.heading_error_rad == 0.0);
}
