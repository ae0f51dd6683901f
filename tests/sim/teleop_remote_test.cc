// Key events from other threads as a command source, and the outcomes a source or a collision gives a trial.
#include "tests/sim/mujoco_warnings_fail.h"  // first: it configures Catch2 for listeners
#include "sim/teleop_remote.h"

#include <catch2/catch.hpp>
#include <thread>

#include "models/robot_model.h"
#include "sim/scene_builder.h"
#include "sim/teleop_trial.h"
#include "tests/test_util.h"
#include "worlds/world.h"

using namespace aplnav;
using namespace aplnav::sim;
using aplnav::test::TempDir;

TEST_CASE("teleop remote: browser key names map to the keys") {
  CHECK(parse_remote_key("ArrowUp") == TeleopKey::kForward);
  CHECK(parse_remote_key("arrowdown") == TeleopKey::kBackward);
  CHECK(parse_remote_key("ArrowLeft") == TeleopKey::kLeft);
  CHECK(parse_remote_key("ArrowRight") == TeleopKey::kRight);
  CHECK(parse_remote_key("W") == TeleopKey::kForward);
  CHECK(parse_remote_key("a") == TeleopKey::kLeft);
  CHECK(parse_remote_key(" ") == TeleopKey::kStop);
  CHECK(parse_remote_key("space") == TeleopKey::kStop);
  CHECK(parse_remote_key("end") == TeleopKey::kEnd);
  CHECK_FALSE(parse_remote_key("q").has_value());
  CHECK_FALSE(parse_remote_key("").has_value());
  CHECK_FALSE(parse_remote_key("ArrowUpp").has_value());
}

TEST_CASE("teleop remote: queued events apply in order at the next poll with their causes") {
  RemoteKeySource src(KeyMapping{0.5, 1.0}, 0);
  CHECK(src.real_time());
  SourceCommand c = src.poll(0.0);
  CHECK(c.twist == Twist{0, 0});
  CHECK(c.cause.empty());
  CHECK_FALSE(c.end);

  CHECK(src.submit(TeleopKey::kForward, true) == 1);
  CHECK(src.submit(TeleopKey::kLeft, true) == 2);
  c = src.poll(0.005);
  CHECK(c.twist == Twist{0.5, 1.0});
  CHECK(c.cause == "key up pressed,left pressed");
  auto applied = src.take_applied();
  REQUIRE(applied.size() == 2);
  CHECK(applied[0].sequence == 1);
  CHECK(applied[1].sequence == 2);
  CHECK(applied[1].t_s == 0.005);
  CHECK(src.take_applied().empty());

  // pressed and released between two polls: recorded as the cause, no twist change
  src.submit(TeleopKey::kRight, true);
  src.submit(TeleopKey::kRight, false);
  c = src.poll(0.01);
  CHECK(c.twist == Twist{0.5, 1.0});
  CHECK(c.cause == "key right pressed,right released");
  // space stops everything
  src.submit(TeleopKey::kStop, true);
  c = src.poll(0.015);
  CHECK(c.twist == Twist{0, 0});
  CHECK_FALSE(c.end);
  // end ends the trial; later events are refused
  src.submit(TeleopKey::kEnd, true);
  c = src.poll(0.02);
  CHECK(c.end);
  CHECK(c.outcome == "ended");
  CHECK(src.ended());
  CHECK(src.submit(TeleopKey::kForward, true) == 0);
}

TEST_CASE("teleop remote: events from another thread all arrive, in order") {
  RemoteKeySource src(KeyMapping{0.5, 1.0}, 0);
  constexpr int kEvents = 2000;
  std::thread sender([&] {
    for (int i = 0; i < kEvents; ++i) src.submit(TeleopKey::kForward, i % 2 == 0);
  });
  std::vector<long> seen;
  double t = 0;
  while (static_cast<int>(seen.size()) < kEvents) {
    src.poll(t);
    t += 0.005;
    for (const auto& a : src.take_applied()) seen.push_back(a.sequence);
  }
  sender.join();
  for (int i = 0; i < kEvents; ++i) REQUIRE(seen[i] == i + 1);
  // the last event was a release: standing still
  CHECK(src.poll(t).twist == Twist{0, 0});
}

TEST_CASE("teleop remote: a quiet connection is abandoned, a requested end keeps its outcome") {
  SECTION("no event and no touch for the idle timeout") {
    RemoteKeySource src(KeyMapping{}, 0.001);
    SourceCommand c;
    // a condition, not a time limit: the first poll after the timeout ends it
    for (double t = 0; !c.end; t += 0.005) c = src.poll(t);
    CHECK(c.outcome == "abandoned");
    CHECK(src.submit(TeleopKey::kForward, true) == 0);
  }
  SECTION("a pending event is no abandonment") {
    RemoteKeySource src(KeyMapping{}, 0.001);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    src.submit(TeleopKey::kForward, true);
    const SourceCommand c = src.poll(0);
    CHECK_FALSE(c.end);
    CHECK(c.twist.v_mps == 0.5);
  }
  SECTION("request_end") {
    RemoteKeySource src(KeyMapping{}, 0);
    src.request_end("stopped");
    src.request_end("other");  // the first request wins
    const SourceCommand c = src.poll(0);
    CHECK(c.end);
    CHECK(c.outcome == "stopped");
  }
  SECTION("finished refuses events") {
    RemoteKeySource src(KeyMapping{}, 0);
    src.finished();
    CHECK(src.ended());
    CHECK(src.submit(TeleopKey::kLeft, true) == 0);
  }
}

namespace {

struct Tiny {
  TempDir dir;
  World world = load_world(std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny");
  models::DiffDriveRobot robot = models::load_diffdrive_urdf(models::default_robot_urdf());
  SceneInfo scene = write_scene(world, robot, SceneOptions{}, dir.file("scene"));
};

}  // namespace

TEST_CASE("teleop remote: a source's outcome and a collision end a recorded trial") {
  Tiny t;
  Simulation sim(t.scene.xml_path, t.robot);
  const std::string log_path = t.dir.file("trial.jsonl");
  SECTION("the source's own outcome is recorded") {
    RemoteKeySource src(KeyMapping{}, 0);
    src.request_end("stopped");
    TrialRecorder rec(log_path);
    const TrialResult r = run_trial(sim, t.robot, src, task_facing_goal(Vec2(1.5, 6.0), Vec2(4.0, 6.0), 0.3),
                                    TrialOptions{}, {{"participant", "P1"}}, &rec);
    CHECK(r.outcome == "stopped");
    CHECK(r.steps == 0);
  }
  SECTION("end_at_collision: driving into the block ends the trial at the first contact") {
    // 0.8 m/s east from x = 3 towards the block's west face at x = 5
    ScriptSource src(parse_command_script("0 twist 0.8 0\n20 end\n", "into-block.txt"), KeyMapping{});
    TrialOptions o;
    o.end_at_collision = true;
    {
      TrialRecorder rec(log_path);
      const TrialResult r =
          run_trial(sim, t.robot, src, task_facing_goal(Vec2(3.0, 4.0), Vec2(9.0, 4.0), 0.3), o, {}, &rec);
      CHECK(r.outcome == "collision");
      CHECK(r.collisions == 1);
      CHECK(r.final_pose.x_m < 5.0);
      CHECK(r.final_pose.x_m > 4.0);
    }
    const TrialLog log = read_trial(log_path);
    REQUIRE(log.outcome.has_value());
    CHECK((*log.outcome)["outcome"] == "collision");
    REQUIRE(log.collisions.size() == 1);
    CHECK(log.collisions[0].begin);
    CHECK(log.collisions[0].step == (*log.outcome)["step"].get<long>());
  }
}
