// The interactive teleoperation window (app/teleop_window.cc) under a virtual X server, driven by keys
// that xdotool sends: the trial it records shows the robot moving. Skips when xvfb-run, xauth or
// xdotool is missing (Debian packages xvfb, xauth, xdotool).
#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>

#include "sim/teleop_trial.h"
#include "tests/test_util.h"

using aplnav::test::TempDir;

namespace {

bool have(const char* program) { return std::system((std::string("command -v ") + program + " > /dev/null 2>&1").c_str()) == 0; }

}  // namespace

TEST_CASE("teleop window: arrow keys sent to the window drive the robot, and Esc ends the recorded trial") {
  if (!have("xvfb-run") || !have("xauth") || !have("xdotool")) {
    WARN("xvfb-run, xauth or xdotool not installed (Debian xvfb, xauth, xdotool): the window test is skipped");
    return;
  }
  TempDir dir;
  const std::string log = dir.file("trial.jsonl");
  const std::string binary = APLNAV_BINARY;
  const std::string world = std::string(APLNAV_SOURCE_DIR) + "/worlds/tiny";
  // the driver: start the window, wait for it and its first states, hold Up for 1.5 s, then left for 0.5 s, then Esc
  const std::string script = dir.write("drive.sh",
      "#!/bin/sh\n"
      "'" + binary + "' teleop --world " + world + " --from west --to east --keyboard --participant kb "
      "--record " + log + " --max-time 60 > " + dir.file("out.txt") + " 2>&1 &\n"
      "P=$!\n"
      "W=''\n"
      "for i in $(seq 1 200); do W=$(xdotool search --name 'aplnav teleop' 2>/dev/null | head -1); "
      "[ -n \"$W\" ] && break; sleep 0.1; done\n"
      "[ -n \"$W\" ] || { kill $P; echo 'no window'; exit 3; }\n"
      // and for the simulation to step (states in the log): on a loaded machine, or under a sanitizer,
      // the first frames can take seconds, and keys sent before would all be read in one step
      "for i in $(seq 1 300); do [ -f '" + log + "' ] && [ $(wc -l < '" + log + "') -ge 4 ] && break; sleep 0.1; done\n"
      "sleep 0.5\n"
      "xdotool keydown --window $W Up; sleep 1.5; xdotool keydown --window $W Left; sleep 0.5\n"
      "xdotool keyup --window $W Left; xdotool keyup --window $W Up; sleep 0.3\n"
      "xdotool key --window $W Escape\n"
      "wait $P\n");
  // a virtual X server that the window cannot reach is the machine's, not the window's fault (seen once
  // on a loaded machine with two cores): such a start is tried once more, with a note
  auto r = aplnav::test::run("timeout 120 xvfb-run -a -s '-screen 0 1280x1024x24' sh " + script);
  if (r.exit_code != 0 &&
      aplnav::test::read_file(dir.file("out.txt")).find("cannot initialise the window system") != std::string::npos) {
    WARN("the virtual X server could not be reached; trying once more: " << r.output);
    std::filesystem::remove(log);
    r = aplnav::test::run("timeout 120 xvfb-run -a -s '-screen 0 1280x1024x24' sh " + script);
  }
  INFO(r.output << aplnav::test::read_file(dir.file("out.txt")));
  REQUIRE(r.exit_code == 0);

  const auto trial = aplnav::sim::read_trial(log);
  REQUIRE(trial.outcome.has_value());
  CHECK((*trial.outcome)["outcome"] == "ended");
  CHECK(trial.header["source"] == "keyboard");
  CHECK(trial.header["real_time"] == true);
  bool up = false, left = false;
  for (const auto& c : trial.commands) {
    up = up || c.cause.find("up pressed") != std::string::npos;
    left = left || c.cause.find("left pressed") != std::string::npos;
  }
  CHECK(up);
  CHECK(left);
  // it moved as the keys asked, in simulated time: the window steps in real time, so how much
  // simulated time a key was held depends on the machine's load; the check does not
  double forward_s = 0, left_s = 0;
  for (std::size_t i = 0; i < trial.commands.size(); ++i) {
    const double until = i + 1 < trial.commands.size() ? trial.commands[i + 1].t_s : trial.states.back().t_s;
    if (trial.commands[i].twist.v_mps > 0) forward_s += until - trial.commands[i].t_s;
    if (trial.commands[i].twist.omega_radps > 0) left_s += until - trial.commands[i].t_s;
  }
  INFO("forward for " << forward_s << " s, left for " << left_s << " s of simulated time");
  REQUIRE(forward_s > 0.3);
  const auto& first = trial.states.front();
  const auto& last = trial.states.back();
  // at 0.5 m/s after a ramp of 1 m/s^2: at least a quarter of v t
  CHECK(std::hypot(last.x_m - first.x_m, last.y_m - first.y_m) > 0.25 * 0.5 * forward_s);
  if (left_s > 0.2) CHECK(std::remainder(last.theta_rad - first.theta_rad, 2 * M_PI) > 0.25 * 1.0 * (left_s - 0.1));
  // and the recording replays
  const auto rp = aplnav::test::run(std::string("'") + binary + "' teleop replay " + log);
  INFO(rp.output);
  CHECK(rp.exit_code == 0);
}
