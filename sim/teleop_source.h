// Command sources of a teleoperation trial: what a participant (or a script standing in for one)
// asks the robot to do, as body twists (v, omega). Keys map to twists the same way for the keyboard
// and for scripted key events; a scripted file may also give twists directly. The twist limiter turns
// a request into wheel set points within the robot's wheel speed and acceleration limits. Pure
// computation, no MuJoCo and no window system: the interactive window feeds a KeySource.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "models/robot_model.h"

namespace aplnav::sim {

// The keys a participant drives with: arrows or WASD, space stops, Esc ends the trial.
enum class TeleopKey { kForward, kBackward, kLeft, kRight, kStop, kEnd };

// Parses a key name: up/w (forward), down/s (backward), left/a, right/d, space/stop, escape/esc/end.
// Returns nullopt for any other name.
std::optional<TeleopKey> parse_key(const std::string& name);
const char* to_string(TeleopKey key);

// How keys map to twists.
struct KeyMapping {
  double v_mps = 0.5;         // forward / backward speed while the key is held [m/s]
  double omega_radps = 1.0;   // turn rate while left / right is held [rad/s]
};

// A requested body twist.
struct Twist {
  double v_mps = 0;
  double omega_radps = 0;
  bool operator==(const Twist&) const = default;
};

// Held keys and the twist they ask for. Space releases every key (stop); forward and backward (or left
// and right) held together cancel.
class KeyState {
 public:
  void press(TeleopKey key);
  void release(TeleopKey key);
  Twist twist(const KeyMapping& mapping) const;
  bool end_requested() const { return end_; }

 private:
  bool forward_ = false, backward_ = false, left_ = false, right_ = false;
  bool end_ = false;
};

// One event of a command script.
struct ScriptEvent {
  enum class Kind { kTwist, kPress, kRelease, kEnd };
  double t_s = 0;
  Kind kind = Kind::kTwist;
  Twist twist;                         // kTwist
  TeleopKey key = TeleopKey::kStop;    // kPress, kRelease
  int line = 0;                        // in the script file
};

// A command script, one event a line, times in seconds from the start of the trial, non-decreasing:
//   # comment (blank lines too)
//   0.0  twist 0.5 0.0       # v [m/s], omega [rad/s] from now on
//   2.0  press left          # a key event, as on the keyboard
//   2.5  release left
//   3.0  press space         # stop
//   9.0  end                 # end the trial (otherwise: it ends at the last event + 1 s)
struct CommandScript {
  std::string path;
  std::vector<ScriptEvent> events;
};

// Parses script text; `name` stands for the file in messages.
// @throws InputError naming name:line for a malformed line, an unknown command or key, a negative or
//   non-finite time, a time earlier than the line before, or events after `end`.
CommandScript parse_command_script(const std::string& text, const std::string& name);
// @throws InputError as parse_command_script, or if the file cannot be read.
CommandScript load_command_script(const std::string& path);

// What a source asks for at one control step.
struct SourceCommand {
  Twist twist;
  bool end = false;       // the trial ends (Esc, `end`, or the script ran out)
  std::string outcome;    // with `end`: the outcome to record, e.g. "abandoned"; "" for "ended"
  std::string cause;      // what changed the twist, e.g. "script line 4" or "key left pressed"; "" if nothing did
};

// A source of commands, polled once per control step with the simulated time.
class CommandSource {
 public:
  virtual ~CommandSource() = default;
  virtual SourceCommand poll(double t_s) = 0;
  // True if the trial must be stepped in real time (a person at the keys).
  virtual bool real_time() const = 0;
  virtual std::string describe() const = 0;
};

// Replays a command script.
class ScriptSource : public CommandSource {
 public:
  ScriptSource(CommandScript script, KeyMapping mapping, bool real_time = false);
  SourceCommand poll(double t_s) override;
  bool real_time() const override { return real_time_; }
  std::string describe() const override { return "script " + script_.path; }

 private:
  CommandScript script_;
  KeyMapping mapping_;
  bool real_time_;
  std::size_t next_ = 0;
  KeyState keys_;
  Twist twist_;
  double end_time_s_ = 0;
};

// Keys pressed and released by a window (or anything else) between polls.
class KeySource : public CommandSource {
 public:
  explicit KeySource(KeyMapping mapping) : mapping_(mapping) {}
  void press(TeleopKey key);
  void release(TeleopKey key);
  // Ends the trial at the next poll (e.g. the window was closed).
  void request_end() { end_ = true; }
  SourceCommand poll(double t_s) override;
  bool real_time() const override { return true; }
  std::string describe() const override { return "keyboard"; }

 private:
  KeyMapping mapping_;
  KeyState keys_;
  std::string pending_cause_;
  bool end_ = false;
};

// Turns requested twists into wheel set points the robot can follow: the wheel rates are scaled down
// together (keeping the path's curvature) to the wheel speed limit, and move towards them with each
// wheel's rim accelerating at most at max_accel (both wheels' changes scaled together, so the twist
// moves straight from the current one to the request). Deterministic: the same requests give the same set points.
class TwistLimiter {
 public:
  explicit TwistLimiter(const models::DiffDriveRobot& robot);
  // The wheel rates for this control step of dt_s seconds [rad/s].
  void update(const Twist& request, double dt_s, double& left_radps, double& right_radps);
  const Twist& current() const { return current_; }

 private:
  double wheel_radius_m_, track_width_m_, wheel_limit_radps_, max_accel_mps2_;
  Twist current_;
};

}  // namespace aplnav::sim
