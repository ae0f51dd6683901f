// Command sources of teleoperation: keys to twists, command scripts and their errors, the twist limiter.
#include "sim/teleop_source.h"

#include <catch2/catch.hpp>
#include <cmath>

#include "models/robot_model.h"
#include "worlds/errors.h"

using namespace aplnav;
using namespace aplnav::sim;
using Catch::Matchers::Contains;

TEST_CASE("teleop keys: arrows and WASD name the same keys, unknown names are rejected") {
  CHECK(parse_key("up") == TeleopKey::kForward);
  CHECK(parse_key("W") == TeleopKey::kForward);
  CHECK(parse_key("a") == TeleopKey::kLeft);
  CHECK(parse_key("Right") == TeleopKey::kRight);
  CHECK(parse_key("space") == TeleopKey::kStop);
  CHECK(parse_key("Escape") == TeleopKey::kEnd);
  CHECK_FALSE(parse_key("q").has_value());
  CHECK_FALSE(parse_key("").has_value());
}

TEST_CASE("teleop keys: held keys add up, opposite keys cancel, space releases everything") {
  KeyMapping m{0.4, 0.8};
  KeyState k;
  CHECK(k.twist(m) == Twist{0, 0});
  k.press(TeleopKey::kForward);
  k.press(TeleopKey::kLeft);
  CHECK(k.twist(m) == Twist{0.4, 0.8});
  k.press(TeleopKey::kBackward);
  CHECK(k.twist(m) == Twist{0.0, 0.8});
  k.press(TeleopKey::kStop);
  CHECK(k.twist(m) == Twist{0, 0});
  CHECK_FALSE(k.end_requested());
  k.press(TeleopKey::kEnd);
  CHECK(k.end_requested());
}

TEST_CASE("teleop script: twists, key events and end are read with their lines") {
  const auto s = parse_command_script("# a comment\n\n0 twist 0.5 0.1\n1.5 press left  # turn\n2 release left\n3 end\n",
                                      "s.txt");
  REQUIRE(s.events.size() == 4);
  CHECK(s.events[0].kind == ScriptEvent::Kind::kTwist);
  CHECK(s.events[0].twist == Twist{0.5, 0.1});
  CHECK(s.events[0].line == 3);
  CHECK(s.events[1].kind == ScriptEvent::Kind::kPress);
  CHECK(s.events[1].key == TeleopKey::kLeft);
  CHECK(s.events[1].t_s == 1.5);
  CHECK(s.events[3].kind == ScriptEvent::Kind::kEnd);
  CHECK(s.events[3].line == 6);
}

TEST_CASE("teleop script: a byte-order mark before the first line is skipped, not read as part of its time") {
  const auto s = parse_command_script("\xEF\xBB\xBF" "0 twist 0.5 0\n1 end\n", "s.txt");
  REQUIRE(s.events.size() == 2);
  CHECK(s.events[0].t_s == 0.0);
  CHECK(s.events[0].line == 1);
  // elsewhere those bytes are still an error
  CHECK_THROWS_WITH(parse_command_script("0 twist 0.5 0\n\xEF\xBB\xBF" "1 end\n", "s.txt"), Contains("s.txt:2"));
}

TEST_CASE("teleop script: a folder given as the script is named as one, not read as a script without events") {
  CHECK_THROWS_WITH(load_command_script(APLNAV_SOURCE_DIR), Contains("command script '" APLNAV_SOURCE_DIR "' is a folder"));
}

TEST_CASE("teleop script: bad lines are errors naming the file and line") {
  CHECK_THROWS_WITH(parse_command_script("0 twist 0.5 0\n2 twist 0 0\n1 twist 1 0\n", "s.txt"),
                    Contains("s.txt:3") && Contains("earlier than the line before"));
  CHECK_THROWS_WITH(parse_command_script("0 press up\n1 press q\n", "s.txt"),
                    Contains("s.txt:2") && Contains("unknown key 'q'"));
  CHECK_THROWS_WITH(parse_command_script("0 twist 0.5\n", "s.txt"), Contains("s.txt:1") && Contains("missing omega_radps"));
  CHECK_THROWS_WITH(parse_command_script("0 twist fast 0\n", "s.txt"), Contains("s.txt:1") && Contains("'fast'"));
  CHECK_THROWS_WITH(parse_command_script("soon twist 1 0\n", "s.txt"), Contains("s.txt:1") && Contains("time 'soon'"));
  CHECK_THROWS_WITH(parse_command_script("0 jump\n", "s.txt"), Contains("s.txt:1") && Contains("unknown command 'jump'"));
  CHECK_THROWS_WITH(parse_command_script("0 twist 1 0 extra\n", "s.txt"), Contains("s.txt:1") && Contains("'extra'"));
  CHECK_THROWS_WITH(parse_command_script("-1 twist 1 0\n", "s.txt"), Contains("s.txt:1") && Contains("negative"));
  CHECK_THROWS_WITH(parse_command_script("0 end\n1 twist 1 0\n", "s.txt"), Contains("s.txt:2") && Contains("after `end`"));
  CHECK_THROWS_WITH(parse_command_script("# nothing\n", "s.txt"), Contains("no events"));
  CHECK_THROWS_WITH(load_command_script("/nonexistent/script.txt"), Contains("/nonexistent/script.txt"));
}

TEST_CASE("teleop script source: events apply at their times, and the trial ends at `end` or 1 s after the last event") {
  ScriptSource src(parse_command_script("0 twist 0.3 0\n1 press up\n2 release up\n", "s"), KeyMapping{0.5, 1.0});
  CHECK_FALSE(src.real_time());
  auto c = src.poll(0.0);
  CHECK(c.twist == Twist{0.3, 0});
  CHECK(c.cause == "script line 1");
  c = src.poll(0.5);
  CHECK(c.twist == Twist{0.3, 0});
  CHECK(c.cause.empty());
  CHECK(src.poll(1.0).twist == Twist{0.5, 0});
  c = src.poll(2.0);
  CHECK(c.twist == Twist{0, 0});
  CHECK_FALSE(c.end);
  CHECK(src.poll(3.0).end);

  ScriptSource ended(parse_command_script("0 twist 0.3 0\n0.5 end\n", "s"), KeyMapping{});
  CHECK_FALSE(ended.poll(0.4).end);
  CHECK(ended.poll(0.5).end);
}

TEST_CASE("teleop key source: presses between polls become one command with their cause") {
  KeySource keys(KeyMapping{0.5, 1.0});
  CHECK(keys.real_time());
  keys.press(TeleopKey::kForward);
  keys.press(TeleopKey::kRight);
  auto c = keys.poll(0);
  CHECK(c.twist == Twist{0.5, -1.0});
  CHECK(c.cause == "key up pressed,right pressed");
  CHECK(keys.poll(0.1).cause.empty());
  keys.press(TeleopKey::kEnd);
  CHECK(keys.poll(0.2).end);
}

TEST_CASE("teleop twist limiter: wheel rates stay within the speed limit and change at most by the acceleration limit") {
  const auto robot = models::load_diffdrive_urdf(models::default_robot_urdf());
  TwistLimiter lim(robot);
  const double dt = 0.005;
  const double step = robot.max_accel_mps2 * dt / robot.wheel_radius_m;
  double l = 0, r = 0, l_prev = 0, r_prev = 0;
  // far beyond the wheel limit: ramps, then saturates with the curvature kept
  const Twist request{10.0, 5.0};
  for (int i = 0; i < 4000; ++i) {
    lim.update(request, dt, l, r);
    CHECK(std::abs(l) <= robot.wheel_speed_limit_radps + 1e-9);
    CHECK(std::abs(r) <= robot.wheel_speed_limit_radps + 1e-9);
    CHECK(std::abs(l - l_prev) <= step + 1e-9);
    CHECK(std::abs(r - r_prev) <= step + 1e-9);
    l_prev = l;
    r_prev = r;
  }
  CHECK(std::max(std::abs(l), std::abs(r)) == Approx(robot.wheel_speed_limit_radps));
  CHECK(lim.current().omega_radps / lim.current().v_mps == Approx(request.omega_radps / request.v_mps));
  // a reachable request is met exactly
  for (int i = 0; i < 4000; ++i) lim.update(Twist{0.2, 0.0}, dt, l, r);
  CHECK(lim.current().v_mps == Approx(0.2));
  CHECK(l == Approx(r));
}

TEST_CASE("teleop twist limiter: a change of request moves the twist straight towards it, without swerving") {
  const auto robot = models::load_diffdrive_urdf(models::default_robot_urdf());
  TwistLimiter lim(robot);
  double l = 0, r = 0;
  // turning on the spot, then straight ahead: omega falls while v rises, in proportion
  for (int i = 0; i < 2000; ++i) lim.update(Twist{0, -1.0}, 0.005, l, r);
  REQUIRE(lim.current().omega_radps == Approx(-1.0));
  int transition = 0;
  for (int i = 0; i < 2000; ++i) {
    lim.update(Twist{0.6, 0.0}, 0.005, l, r);
    const Twist c = lim.current();
    // on the segment from (0, -1) to (0.6, 0): (v - 0) / 0.6 == (omega + 1) / 1
    CHECK(c.v_mps / 0.6 == Approx(c.omega_radps + 1.0).margin(1e-9));
    transition += c.v_mps < 0.6 - 1e-9;
  }
  CHECK(transition > 10);
  CHECK(lim.current().v_mps == Approx(0.6));
}
