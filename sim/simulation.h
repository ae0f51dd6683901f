// Executing a planned path in MuJoCo: the scene's robot driven by the path tracker, with the trajectory
// logged, collisions with obstacles counted and the outcome judged. A Simulation owns its mjData (state)
// and shares its compiled mjModel (description, read-only) with any other simulation of the same scene;
// the robot description (copied) and the path are inputs. Runs are deterministic:
// the same path on the same scene gives the same trajectory, bit for bit.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "models/robot_model.h"
#include "sim/mujoco_handles.h"
#include "sim/path_tracker.h"

namespace aplnav::sim {

struct RunOptions {
  TrackerParams tracker;
  bool tracker_defaults = true;   // use default_tracker_params(robot) instead of `tracker`
  double log_period_s = 0.02;     // trajectory samples every 20 ms (and the last state)
  bool stop_on_collision = false; // end the run at the first obstacle contact
  double max_time_s = 0;          // 0: 2 x planned time + 30 s
  bool record_controls = false;   // keep every step's wheel set points (for replays and benchmarks)
};

// One row of the trajectory log.
struct TrajectorySample {
  double t_s = 0;
  double x_m = 0, y_m = 0, theta_rad = 0;
  double v_mps = 0, omega_radps = 0;             // measured body twist
  double wheel_left_radps = 0, wheel_right_radps = 0;  // measured wheel rates
  int path_index = 0;                            // nearest path segment
  double cross_track_m = 0;
};

enum class Outcome { kReached, kCollision, kStuck, kTimeout };
const char* to_string(Outcome outcome);

struct RunSummary {
  Outcome outcome = Outcome::kTimeout;
  double executed_time_s = 0;     // until the robot stood still at the goal (or the run ended)
  double planned_time_s = 0;
  double path_length_m = 0;
  double driven_distance_m = 0;
  double cross_track_max_m = 0;
  double cross_track_mean_m = 0;  // time average over the run
  int collisions = 0;             // separate episodes of chassis-obstacle contact
  double collision_time_s = 0;
  double goal_error_m = 0;        // distance from the final pose to the path's last point
  double goal_tolerance_m = 0;    // the tracker's: reached only within it, standing still
  double cross_track_bound_m = 0; // the tracker's bound (planning_clearance_m - footprint radius)
  long steps = 0;
  std::vector<double> segment_time_s;  // time spent with each segment nearest
  std::vector<std::string> mujoco_warnings;  // what MuJoCo counted in mjData
};

struct RunResult {
  RunSummary summary;
  std::vector<TrajectorySample> trajectory;
  std::vector<std::array<double, 2>> controls;  // (left, right) [rad/s] per step, if recorded
};

class Simulation {
 public:
  // Compiles the scene (from write_scene) holding `robot`.
  // @throws InputError if the MJCF does not compile or lacks the robot's joints and actuators.
  Simulation(const std::string& scene_xml, const models::DiffDriveRobot& robot);
  // The same on a model compiled once (load_shared_mjcf) and shared: this simulation gets its own mjData.
  // `scene_xml` names the scene in messages.
  // @throws InputError if the model lacks the robot's joints and actuators.
  Simulation(SharedModel model, const models::DiffDriveRobot& robot, const std::string& scene_xml);

  // Places the robot at the path's start facing its first segment and executes the path.
  // @throws InputError for an invalid path.
  RunResult run(const PlannedPath& path, const RunOptions& options = {});

  // Places frame B at (x, y, theta) at rest, wheels still.
  void reset(double x_m, double y_m, double theta_rad);
  // Bare stepping with constant wheel set points, for comparison (benchmarks).
  void step_open_loop(double left_radps, double right_radps, long steps);
  // Bare stepping replaying recorded wheel set points, one per step.
  void replay(const std::vector<std::array<double, 2>>& controls);

  // The measured pose of frame B.
  RobotPose pose() const;
  const mjModel& model() const { return *model_; }
  const SharedModel& shared_model() const { return model_; }
  mjData& data() { return *data_; }
  // True if the chassis touches an obstacle in the current contacts.
  bool in_collision() const;

 private:
  const models::DiffDriveRobot robot_;  // a copy: the tracker refers to it during runs
  SharedModel model_;
  DataPtr data_;
  int root_qpos_ = 0, root_dof_ = 0;
  int left_dof_ = 0, right_dof_ = 0;
  int left_act_ = 0, right_act_ = 0;
  int chassis_geom_ = 0;
};

// Writes the trajectory as CSV: t_s,x_m,y_m,theta_rad,v_mps,omega_radps,wheel_left_radps,
// wheel_right_radps,path_index,cross_track_m.
// @throws InputError if the file cannot be written.
void write_trajectory_csv(const std::vector<TrajectorySample>& trajectory, const std::string& path);

// Reads a trajectory CSV written by write_trajectory_csv.
// @throws InputError naming the line for a malformed row.
std::vector<TrajectorySample> read_trajectory_csv(const std::string& path);

}  // namespace aplnav::sim
