// Key mapping, command scripts and the twist limiter of teleoperation.
#include "sim/teleop_source.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "worlds/errors.h"
#include "worlds/input_file.h"

namespace aplnav::sim {

std::optional<TeleopKey> parse_key(const std::string& name) {
  std::string n = name;
  for (char& c : n) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (n == "up" || n == "w") return TeleopKey::kForward;
  if (n == "down" || n == "s") return TeleopKey::kBackward;
  if (n == "left" || n == "a") return TeleopKey::kLeft;
  if (n == "right" || n == "d") return TeleopKey::kRight;
  if (n == "space" || n == "stop") return TeleopKey::kStop;
  if (n == "escape" || n == "esc" || n == "end") return TeleopKey::kEnd;
  return std::nullopt;
}

const char* to_string(TeleopKey key) {
  switch (key) {
    case TeleopKey::kForward: return "up";
    case TeleopKey::kBackward: return "down";
    case TeleopKey::kLeft: return "left";
    case TeleopKey::kRight: return "right";
    case TeleopKey::kStop: return "space";
    case TeleopKey::kEnd: return "escape";
  }
  return "?";
}

void KeyState::press(TeleopKey key) {
  switch (key) {
    case TeleopKey::kForward: forward_ = true; break;
    case TeleopKey::kBackward: backward_ = true; break;
    case TeleopKey::kLeft: left_ = true; break;
    case TeleopKey::kRight: right_ = true; break;
    case TeleopKey::kStop: forward_ = backward_ = left_ = right_ = false; break;
    case TeleopKey::kEnd: end_ = true; break;
  }
}

void KeyState::release(TeleopKey key) {
  switch (key) {
    case TeleopKey::kForward: forward_ = false; break;
    case TeleopKey::kBackward: backward_ = false; break;
    case TeleopKey::kLeft: left_ = false; break;
    case TeleopKey::kRight: right_ = false; break;
    case TeleopKey::kStop:
    case TeleopKey::kEnd: break;
  }
}

Twist KeyState::twist(const KeyMapping& mapping) const {
  Twist t;
  t.v_mps = mapping.v_mps * ((forward_ ? 1 : 0) - (backward_ ? 1 : 0));
  t.omega_radps = mapping.omega_radps * ((left_ ? 1 : 0) - (right_ ? 1 : 0));
  return t;
}

namespace {

const char* kScriptHelp =
    "expected `<t_s> twist <v_mps> <omega_radps>`, `<t_s> press <key>`, `<t_s> release <key>` or `<t_s> end` "
    "(keys: up down left right w a s d space escape)";

double read_number(std::istringstream& in, const std::string& where, const char* what) {
  std::string word;
  if (!(in >> word)) throw InputError(where + ": missing " + what + "; " + kScriptHelp);
  std::size_t used = 0;
  double value = 0;
  try {
    value = std::stod(word, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != word.size() || !std::isfinite(value)) {
    throw InputError(where + ": " + what + " '" + word + "' is not a finite number; " + kScriptHelp);
  }
  return value;
}

}  // namespace

CommandScript parse_command_script(const std::string& text, const std::string& name) {
  CommandScript script;
  script.path = name;
  // a byte-order mark (some Windows editors write one) is no part of the first line's time
  const bool bom = text.rfind("\xEF\xBB\xBF", 0) == 0;
  std::istringstream lines(bom ? text.substr(3) : text);
  std::string line;
  int line_no = 0;
  double last_t = 0;
  bool ended = false;
  while (std::getline(lines, line)) {
    ++line_no;
    // strip comments and blank lines
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    std::istringstream in(line);
    std::string first;
    if (!(in >> first)) continue;
    const std::string where = name + ":" + std::to_string(line_no);
    if (ended) throw InputError(where + ": an event after `end` (line " + std::to_string(script.events.back().line) + ")");

    // time, then the command
    std::istringstream tin(first);
    ScriptEvent ev;
    ev.line = line_no;
    ev.t_s = read_number(tin, where, "time");
    if (ev.t_s < 0) throw InputError(where + ": time " + first + " is negative; times count seconds from the start");
    if (ev.t_s < last_t) {
      throw InputError(where + ": time " + first + " s is earlier than the line before (" + std::to_string(last_t) +
                       " s); events must be in time order");
    }
    std::string command;
    if (!(in >> command)) throw InputError(where + ": missing command after the time; " + kScriptHelp);
    if (command == "twist") {
      ev.kind = ScriptEvent::Kind::kTwist;
      ev.twist.v_mps = read_number(in, where, "v_mps");
      ev.twist.omega_radps = read_number(in, where, "omega_radps");
    } else if (command == "press" || command == "release") {
      ev.kind = command == "press" ? ScriptEvent::Kind::kPress : ScriptEvent::Kind::kRelease;
      std::string key;
      if (!(in >> key)) throw InputError(where + ": missing key name; " + kScriptHelp);
      const auto k = parse_key(key);
      if (!k) throw InputError(where + ": unknown key '" + key + "'; keys: up down left right w a s d space escape");
      ev.key = *k;
    } else if (command == "end") {
      ev.kind = ScriptEvent::Kind::kEnd;
      ended = true;
    } else {
      throw InputError(where + ": unknown command '" + command + "'; " + kScriptHelp);
    }
    std::string extra;
    if (in >> extra) throw InputError(where + ": unexpected '" + extra + "' at the end of the line; " + kScriptHelp);
    last_t = ev.t_s;
    script.events.push_back(ev);
  }
  if (script.events.empty()) throw InputError(name + ": the script has no events; " + kScriptHelp);
  return script;
}

CommandScript load_command_script(const std::string& path) {
  reject_non_regular_file(path, "command script");
  std::ifstream in(path);
  if (!in) throw InputError("command script '" + path + "' does not exist or cannot be read");
  std::stringstream text;
  text << in.rdbuf();
  return parse_command_script(text.str(), path);
}

ScriptSource::ScriptSource(CommandScript script, KeyMapping mapping, bool real_time)
    : script_(std::move(script)), mapping_(mapping), real_time_(real_time) {
  // without an explicit `end` the trial lasts one second past the last event
  end_time_s_ = script_.events.empty() ? 0 : script_.events.back().t_s + 1.0;
}

SourceCommand ScriptSource::poll(double t_s) {
  SourceCommand cmd;
  // apply every event due by now, in file order
  while (next_ < script_.events.size() && script_.events[next_].t_s <= t_s + 1e-12) {
    const ScriptEvent& ev = script_.events[next_++];
    cmd.cause += (cmd.cause.empty() ? "script line " : ",") + std::to_string(ev.line);
    switch (ev.kind) {
      case ScriptEvent::Kind::kTwist: twist_ = ev.twist; break;
      case ScriptEvent::Kind::kPress:
        keys_.press(ev.key);
        twist_ = keys_.twist(mapping_);
        break;
      case ScriptEvent::Kind::kRelease:
        keys_.release(ev.key);
        twist_ = keys_.twist(mapping_);
        break;
      case ScriptEvent::Kind::kEnd: cmd.end = true; break;
    }
  }
  cmd.twist = twist_;
  if (keys_.end_requested() || t_s >= end_time_s_) cmd.end = true;
  return cmd;
}

void KeySource::press(TeleopKey key) {
  keys_.press(key);
  pending_cause_ += (pending_cause_.empty() ? "key " : ",") + std::string(to_string(key)) + " pressed";
}

void KeySource::release(TeleopKey key) {
  keys_.release(key);
  pending_cause_ += (pending_cause_.empty() ? "key " : ",") + std::string(to_string(key)) + " released";
}

SourceCommand KeySource::poll(double /*t_s*/) {
  SourceCommand cmd;
  cmd.twist = keys_.twist(mapping_);
  cmd.end = end_ || keys_.end_requested();
  cmd.cause = std::move(pending_cause_);
  pending_cause_.clear();
  return cmd;
}

TwistLimiter::TwistLimiter(const models::DiffDriveRobot& robot)
    : wheel_radius_m_(robot.wheel_radius_m),
      track_width_m_(robot.track_width_m),
      wheel_limit_radps_(robot.wheel_speed_limit_radps),
      max_accel_mps2_(robot.max_accel_mps2) {}

void TwistLimiter::update(const Twist& request, double dt_s, double& left_radps, double& right_radps) {
  // the requested wheel rates, scaled together into the wheel speed limit
  double l = (request.v_mps - 0.5 * track_width_m_ * request.omega_radps) / wheel_radius_m_;
  double r = (request.v_mps + 0.5 * track_width_m_ * request.omega_radps) / wheel_radius_m_;
  const double peak = std::max(std::abs(l), std::abs(r));
  if (wheel_limit_radps_ > 0 && peak > wheel_limit_radps_) {
    l *= wheel_limit_radps_ / peak;
    r *= wheel_limit_radps_ / peak;
  }

  // each wheel's rim accelerates at most at the robot's linear acceleration limit; both wheels' changes
  // are scaled together, so that the twist moves straight towards the request (independent clamping
  // would let the wheel with less to change arrive first and the robot swerve)
  const double l_now = (current_.v_mps - 0.5 * track_width_m_ * current_.omega_radps) / wheel_radius_m_;
  const double r_now = (current_.v_mps + 0.5 * track_width_m_ * current_.omega_radps) / wheel_radius_m_;
  if (max_accel_mps2_ > 0) {
    const double step = max_accel_mps2_ * dt_s / wheel_radius_m_;
    const double change = std::max(std::abs(l - l_now), std::abs(r - r_now));
    if (change > step) {
      l = l_now + (l - l_now) * (step / change);
      r = r_now + (r - r_now) * (step / change);
    }
  }
  left_radps = l;
  right_radps = r;
  current_.v_mps = 0.5 * wheel_radius_m_ * (l + r);
  current_.omega_radps = wheel_radius_m_ * (r - l) / track_width_m_;
}

}  // namespace aplnav::sim
