// Teleoperation in the browser, the server's side: a participant's trial runs the MuJoCo simulation
// in real time on a thread of its own with the desktop's teleoperation core (sim::run_trial, the same
// robot and TwistLimiter), fed by the key events their page sends, and is recorded as it happens in
// the format of `aplnav teleop --record` (sim::TrialRecorder, its background writer: every 0.1 s the
// lines go to a thread that writes and flushes them at once, so a killed server loses about the last
// 0.15 s and a slow disk never holds up the simulation), one file per trial, so `aplnav teleop replay` and `aplnav teleop
// analyze` work on it. Nothing here knows HTTP: each method answers a status and a JSON body that a
// route sends as they are.
//
// The routes that would call it (the participant authenticated by their token, the API passing
// their normalised id; start, goal and trial kind are the API's: the condition's task, "training" or
// "main"):
//   POST /api/teleop/start   start(TeleopStart)    -> 201 {"trial": n, ...}; 409 a trial of theirs runs;
//                                                     503 {"error", "retry_after_s"} when full; 400 bad task
//   POST /api/teleop/key     key(id, body)         {"trial": N, "key": "ArrowUp"|"w"|...|"end",
//                                                     "action": "press"|"release"} -> 200 {"accepted", "sequence"};
//                                                     400 malformed; 404 no trial; 409 ended or not this trial
//   GET  /api/teleop/state?since=K  state(id, K)   -> 200 the live state (the trail from index K on); 404 no trial
//   POST /api/teleop/end     end(id)               -> 200 state (the participant's "end" button; same as key end)
// A second driving page of the same participant (another tab with their token) is not told apart:
// it drives the same running trial, and its start is refused with 409 while that trial runs. The
// page polls the state at 20 Hz or more; a participant whose page sends no event and no poll for
// `idle_timeout_s` (a lost connection) has their trial ended as "abandoned", recorded with its outcome
// line; they may then start another trial. Outcomes: "reached" (within the goal tolerance), "collision"
// (the chassis touched an obstacle: it ends the trial, as the study's outcomes are reached, collision
// and time limit; `end_on_collision` false keeps driving and counts contacts), "timeout" (after
// `max_time_s`), "ended" (the participant's end key or button), "abandoned" (no sign of life),
// "stopped" (the server was stopped, stop() or the destructor), "failed" (the log could not be
// written; the error is in the state's "error").
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "models/robot_model.h"
#include "planner/scenario.h"
#include "planner/weights.h"
#include "sim/teleop_analysis.h"
#include "sim/teleop_source.h"
#include "sim/teleop_trial.h"

namespace aplnav::study {

struct TeleopServiceOptions {
  std::string folder;                // trial logs go here (created if missing), e.g. beside the database
  int max_concurrent = 4;            // trials running at once; a start beyond gets 503 "full"
  double idle_timeout_s = 10;        // no event and no state poll for this long: "abandoned"
  double max_time_s = 300;           // a trial ends with "timeout" after this long
  double goal_tolerance_m = 0.3;
  bool end_on_collision = true;      // a collision ends the trial ("collision")
  sim::KeyMapping keys;              // 0.5 m/s, 1 rad/s while a key is held, as `aplnav teleop`
  // the robot: "" = models/diffdrive (default_robot_urdf); fallback wheel speed limit (0: the URDF's);
  // rim acceleration limit
  std::string robot_urdf;
  double wheel_speed_limit_fallback_radps = 0;
  double max_accel_mps2 = 1.0;
  // the scene, as `aplnav teleop`'s defaults
  double timestep_s = 0.005;
  double obstacle_height_m = 1.2;
  double wall_height_m = 2.5;
  double retry_after_s = 5;          // what a "full" answer suggests
};

// A trial to start.
struct TeleopStart {
  std::string participant;   // the normalised participant id (recorded in the header)
  std::string kind;          // "training" or "main" (recorded in the header as "trial_kind")
  // the world and the participant's rules to draw on the floor and record: the study's scenario with
  // their current specification (base.with_rules(rules_yaml, name)), or without rules (training
  // before any rule, or a condition without); not kept after start() returns
  const planner::Scenario* scenario = nullptr;
  std::string from, to;      // area ids or "x,y" (Scenario::point); the robot starts facing the goal
};

// A service's answer: an HTTP status and the JSON body to send with it ({"error": message} for 4xx/5xx).
struct TeleopReply {
  int status = 200;
  nlohmann::json body;
};

// How a trial kept real time and how fast commands reached the published pose (the bench reads it).
struct TeleopTrialStats {
  std::string participant;
  int trial = 0;
  std::string outcome;               // "" while running
  double simulated_s = 0;            // the trial's simulated time so far
  double wall_s = 0;                 // wall-clock time from the first step to the latest
  double cpu_s = 0;                  // CPU time of the trial's thread over wall_s (simulated_s / cpu_s: how
                                     // many times faster than real time it could run on a core of its own)
  double max_lag_s = 0;              // largest lag of the simulation behind the wall clock
  double max_lag_t_s = 0;            // the simulated time it occurred at
  long steps_behind = 0;             // steps that found the simulation more than one step behind
  // per applied key event: from submission to publishing the first state after the command's step [s]
  std::vector<double> latencies_s;
};

// The rule compliance of a recorded trial against a specification: the driven path's figures for the
// rules' zones (up to the goal), and the planner's path for the same start and goal under the
// weights, both judged by the same zones (as `aplnav teleop analyze` does per column). `scenario`
// holds the participant's rules (the study's scenario with_rules of their specification); the
// export calls it with scenario.weights("initial") for the initial specification and with the
// learning session's w_final for the final one (the driven figures are the same for both: they
// depend on the rules, not on the weights). Speed limits are factors of the scenario's v_max.
struct TrialCompliance {
  sim::TrajectoryFigures driven;
  sim::TrajectoryFigures planned;
};
// @throws InputError if the log recorded no state.
TrialCompliance trial_compliance(const sim::TrialLog& log, const planner::Scenario& scenario,
                                 const planner::Weights& weights);
// {"driven": figures_json, "planned": figures_json}
nlohmann::ordered_json compliance_json(const TrialCompliance& compliance);

class TeleopService {
 public:
  // @throws InputError for an option out of range, a folder that cannot be made, or a robot that does not load.
  explicit TeleopService(TeleopServiceOptions options);
  // Stops every running trial ("stopped", recorded) and waits for their threads.
  ~TeleopService();
  TeleopService(const TeleopService&) = delete;
  TeleopService& operator=(const TeleopService&) = delete;

  // Starts the participant's next trial: builds the scene (world, robot, the rules drawn on the floor),
  // opens the log `<folder>/<participant>-<kind>-<n>.jsonl` (n the first unused, from 1) and starts
  // the simulation on a thread of its own. 201 {"trial": n, "kind", "file", "start": [x, y, theta],
  // "goal": [x, y], "goal_tolerance_m", "max_time_s", "keys": {"v_mps", "omega_radps"}}; 400 for a bad kind, start or goal
  // (named); 409 while a trial of theirs runs; 503 when max_concurrent trials run or the service stops.
  TeleopReply start(const TeleopStart& request);
  // A key event of the participant's page, as JSON {"trial": N, "key": NAME, "action": "press"|"release"}
  // (keys: sim::parse_remote_key; "end" ends the trial, "space" stops). 200 {"accepted": true,
  // "sequence": k}; 400 for a body that is not such an object (an unknown or missing field, a wrong
  // type, an unknown key or action, each named); 404 if the participant never started a trial; 409 if
  // N is not their latest trial or it has ended. An event that arrives in the instant between the
  // trial's last control step and its end is accepted and never applied.
  TeleopReply key(const std::string& participant, const nlohmann::json& event);
  // Ends the participant's running trial ("ended"), e.g. an end button; 200 with state(); 404; 409 ended.
  TeleopReply end(const std::string& participant);
  // The participant's latest trial (running or ended) for the page's view, and a sign of life:
  // 200 {"trial", "kind", "file", "running", "step", "t_s", "pose": [x, y, theta], "distance_to_goal_m",
  //      "driven_m", "collisions", "colliding", "start": [x, y, theta], "goal": [x, y],
  //      "goal_tolerance_m", "max_time_s", "trail_from": K, "trail": [[x, y], ...] (the poses every
  //      0.05 s from index K on; K is clamped to the trail's length), "trail_length",
  //      "outcome": null | "reached" | "collision" | "timeout" | "ended" | "abandoned" | "stopped" | "failed",
  //      "time_to_goal_s": null | t, "error": null | message}; 404 if they never started one.
  TeleopReply state(const std::string& participant, long since = 0);

  // Trials running now.
  int running() const;
  // Waits until the participant's latest trial has ended, at most `timeout`; true if it has. Not a
  // sign of life (tests use it to wait for abandonment).
  bool wait_until_ended(const std::string& participant, std::chrono::milliseconds timeout);
  // The participant's latest trial's figures (nullopt if none).
  std::optional<TeleopTrialStats> stats(const std::string& participant) const;
  // Ends every running trial ("stopped"), waits for them and refuses new ones (503).
  void stop();

  const TeleopServiceOptions& options() const { return options_; }
  const models::DiffDriveRobot& robot() const { return robot_; }

 private:
  struct Trial;
  std::shared_ptr<Trial> latest(const std::string& participant) const;
  void run(const std::shared_ptr<Trial>& trial);

  const TeleopServiceOptions options_;
  models::DiffDriveRobot robot_;
  std::string robot_urdf_;  // absolute
  mutable std::mutex mutex_;
  std::condition_variable ended_;
  // guarded by mutex_
  std::map<std::string, std::shared_ptr<Trial>> trials_;  // each participant's latest trial
  std::map<std::string, bool> starting_;                   // participants whose start() is building
  int running_ = 0;                                        // trials started and not ended, starting ones included
  bool stopping_ = false;
};

}  // namespace aplnav::study
