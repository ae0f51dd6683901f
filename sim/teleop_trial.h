// A teleoperation trial: a command source drives the scene's robot in MuJoCo (in real time for a
// person, as fast as possible for a script), and everything is recorded as it happens in a JSON Lines
// log, one object a line, appended and flushed often enough that a killed process loses at most the
// last flush period:
//   {"type":"header", participant, world, rules, task, start_time, timestep_s, ...}   once, first
//   {"type":"command","step":k,"t_s":..,"v_mps":..,"omega_radps":..,"cause":..}  when the request changes
//   {"type":"state","step":k,"t_s":..,"x_m":..,"y_m":..,"theta_rad":..,"v_mps":..,"omega_radps":..,
//    "wheel_left_radps":..,"wheel_right_radps":..}                                   every state period
//   {"type":"collision","step":k,"t_s":..,"x_m":..,"y_m":..,"event":"begin"|"end"}
//   {"type":"outcome","outcome":"reached"|"ended"|"timeout"|...,"step":k,...}          once, last
// (a source may end a trial with an outcome of its own, e.g. "abandoned"; TrialOptions::end_at_collision
// ends it with "collision")
// A command takes effect at control step `step` (before MuJoCo step `step` -> `step + 1`); a state is
// the pose after `step` steps. Since the simulation is deterministic, re-applying the commands at their
// steps through the same twist limiter reproduces the trajectory (replay_trial). Several trials may be
// appended to one file; each starts with its header.
#pragma once

#include <condition_variable>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "models/robot_model.h"
#include "sim/simulation.h"
#include "sim/teleop_source.h"
#include "worlds/geometry.h"
#include "worlds/world.h"

namespace aplnav::sim {

struct TrialTask {
  Vec2 start = Vec2::Zero();   // [m]
  double start_theta_rad = 0;
  Vec2 goal = Vec2::Zero();    // [m]
  double goal_tolerance_m = 0.3;
};

struct TrialOptions {
  double state_period_s = 0.05;  // robot state logged at 20 Hz
  double flush_period_s = 0.1;   // log flushed every 0.1 s of simulated time (and of wall-clock time)
  double max_time_s = 1800;      // the trial ends with "timeout" after this long
  bool end_at_goal = true;       // the trial ends with "reached" once within the goal tolerance
  bool end_at_collision = false; // the trial ends with "collision" when the chassis first touches an obstacle
  KeyMapping keys;
};

// What an observer (the window) sees at each control step.
struct TrialFrame {
  long step = 0;
  double t_s = 0;
  RobotPose pose;
  double distance_to_goal_m = 0;
  double driven_m = 0;
  int collisions = 0;
  Twist twist;  // the twist currently applied
  // real-time trials: the simulation trails the wall clock by more than a step (an observer that
  // draws should wait until it has caught up, or drawing slower than the frame period stalls it)
  bool behind_real_time = false;
};

// Appends JSON lines to a file and flushes them to the operating system on request, so that a killed
// process leaves every flushed line in the file. A file that does not end with a newline (a torn line
// of an earlier, killed trial) gets one first.
//
// With `background`, a thread of the recorder's own does the writing: write() and flush() never wait
// for the disk (on a loaded machine a write can be held back for a tenth of a second, which a
// real-time trial must not wait for); flush() hands the lines written so far to that thread, which
// writes and flushes them at once. A write error surfaces at the next flush() or at close().
class TrialRecorder {
 public:
  // @throws InputError if the file cannot be opened for appending.
  explicit TrialRecorder(const std::string& path, bool background = false);
  // Closes the file (background: after writing every line); errors are lost here, close() reports them.
  ~TrialRecorder();
  TrialRecorder(const TrialRecorder&) = delete;
  TrialRecorder& operator=(const TrialRecorder&) = delete;

  void write(const nlohmann::ordered_json& line);
  // @throws InputError if writing failed (disk full).
  void flush();
  // Background: waits until every line handed over by flush() is in the file. Otherwise a no-op.
  // @throws InputError if writing failed.
  void wait_written();
  // Writes every line (flushed or not) and closes the file; later calls do nothing.
  // @throws InputError if writing failed.
  void close();
  const std::string& path() const { return path_; }

 private:
  void writer_loop();

  std::string path_;
  std::FILE* file_ = nullptr;
  const bool background_;
  std::string pending_;  // background: written, not yet handed over (the caller's thread only)
  std::mutex mutex_;
  std::condition_variable handed_cv_, written_cv_;
  // guarded by mutex_ (background)
  std::string handed_;
  long handed_count_ = 0, written_count_ = 0;
  bool closing_ = false, failed_ = false;
  std::thread writer_;
};

struct TrialResult {
  std::string outcome;  // "reached", "ended", "timeout", "collision" or the source's own (SourceCommand::outcome)
  long steps = 0;
  double time_s = 0;
  double time_to_goal_s = -1;  // -1: not reached
  RobotPose final_pose;
  double distance_to_goal_m = 0;
  double driven_m = 0;
  int collisions = 0;
  double collision_time_s = 0;
  int commands = 0;
  int states = 0;
};

// Runs one trial: places the robot at the task's start, then per control step observes, polls the
// source, logs, limits the twist and steps MuJoCo. `header` gets the trial's own fields added (type,
// format, start_time, timestep_s, task, key mapping, source, state_period_s) and is written first.
// `observer` (may be empty) is called every step; returning false ends the trial ("ended").
// Real-time sources are paced to the wall clock.
// @throws InputError if the log cannot be written.
TrialResult run_trial(Simulation& sim, const models::DiffDriveRobot& robot, CommandSource& source,
                      const TrialTask& task, const TrialOptions& options, nlohmann::ordered_json header,
                      TrialRecorder* recorder, const std::function<bool(const TrialFrame&)>& observer = {});

// What a trial's header records so that replay and analysis rebuild its setup: the world (its exact
// file), the rules file, the robot, the planner's lattice and v_max, the scene's heights. `aplnav
// teleop` and the study's teleoperation service (study/teleop_service.h) both write it.
struct TrialSetupRecord {
  std::string participant;
  std::string rules_path = "none";  // absolute, or "none"
  std::string from, to;             // the task as given: area ids or "x,y"
  std::string robot_name;
  std::string robot_urdf;           // absolute
  double wheel_speed_limit_fallback_radps = 0;  // the robot's --wheel-speed-limit
  double lattice_m = 1.0;
  double v_max_mps = 1.0;           // the planner's full speed: speed limits are factors of it
  double obstacle_height_m = 1.2;
  double wall_height_m = 2.5;
};

// The header fields of a trial on `world` (run_trial adds its own); callers may add more (a script).
nlohmann::ordered_json trial_header(const World& world, const TrialSetupRecord& setup);

// The task from start to goal, the robot placed at the start facing the goal.
TrialTask task_facing_goal(const Vec2& start, const Vec2& goal, double goal_tolerance_m);

// One recorded state.
struct LoggedState {
  long step = 0;
  double t_s = 0, x_m = 0, y_m = 0, theta_rad = 0, v_mps = 0, omega_radps = 0;
};
struct LoggedCommand {
  long step = 0;
  double t_s = 0;
  Twist twist;
  std::string cause;
};
struct LoggedCollision {
  long step = 0;
  double t_s = 0, x_m = 0, y_m = 0;
  bool begin = true;
};

// One trial as read back from a log.
struct TrialLog {
  nlohmann::json header;
  std::vector<LoggedCommand> commands;
  std::vector<LoggedState> states;
  std::vector<LoggedCollision> collisions;
  std::optional<nlohmann::json> outcome;  // absent if the process died before the end
  bool torn = false;                      // a partial last line was dropped
  int line = 0;                           // line of the header in the file

  double timestep_s() const;
  TrialTask task() const;
  std::string participant() const;
};

// Reads every trial of a log. A line that is not valid JSON is tolerated only as the last line of a
// trial (a line torn by a kill), and dropped with `torn` set.
// @throws InputError naming file:line for an unreadable file, a malformed line elsewhere, a line
//   without a known "type", missing fields, records before the first header, or steps that go back.
std::vector<TrialLog> read_trial_log(const std::string& path);
// The trial number `index` (1-based; 0 = the last one) of a log.
// @throws InputError as read_trial_log, or if there is no such trial.
TrialLog read_trial(const std::string& path, int index = 0);

struct ReplayResult {
  long steps = 0;
  RobotPose final_pose;      // after `steps` steps
  RobotPose recorded_pose;   // the log's pose at that step
  double position_error_m = 0;
  double heading_error_rad = 0;
  std::vector<LoggedState> states;  // the re-simulated states at the recorded states' steps
};

// Re-simulates a trial from its command stream up to its last recorded state (the outcome's step if
// the trial ended) and compares the poses.
// @throws InputError if the log has no state to compare with.
ReplayResult replay_trial(Simulation& sim, const models::DiffDriveRobot& robot, const TrialLog& log);

}  // namespace aplnav::sim
