// A pure-pursuit path-tracking controller for a differential-drive robot: follows a planned polyline,
// drives each segment at its planned speed (slowing ahead of slower segments, in turns where the wheel
// speed limit binds, and towards the goal), respects wheel speed and acceleration limits, stops within
// a tolerance of the goal and notices when it makes no progress. Pure computation: it knows nothing of
// MuJoCo, so it runs on any plant.
#pragma once

#include <string>
#include <vector>

#include "models/robot_model.h"
#include "worlds/geometry.h"

namespace aplnav::sim {

// The controller's input: a path as the planner produces it, in the map frame.
struct PlannedPath {
  std::vector<Vec2> points;               // [m], at least two
  std::vector<double> segment_speed_mps;  // one per segment (points.size() - 1), > 0

  // Sum of segment length / speed [s].
  double planned_time_s() const;
  double length_m() const;
};

// @throws InputError if the path has fewer than two points, a speed count other than one per segment,
//   a non-positive or non-finite speed, or no length at all.
void validate_path(const PlannedPath& path);

// Reads a path from CSV, one point a line: `x_m,y_m,speed_mps`, the speed being that of the segment
// starting at the point (ignored on the last line), as `aplnav plan --json` lists its points. Blank
// lines, lines starting with '#' and a header line starting with "x" are skipped.
// @throws InputError naming file:line for a malformed line, and as validate_path.
PlannedPath load_planned_path_csv(const std::string& path);

struct TrackerParams {
  double lookahead_min_m = 0.35;      // pure-pursuit lookahead at standstill [m]
  double lookahead_time_s = 0.35;     // added lookahead per m/s of speed [s]
  double goal_tolerance_m = 0.10;     // reached when this close to the last point [m]
  double rotate_in_place_rad = 1.2;   // heading error above which the robot turns on the spot
  double turn_rate_radps = 1.5;       // on-the-spot turn rate (capped by the wheel limit)
  double stuck_time_s = 5.0;          // no progress for this long means stuck
  double stuck_progress_m = 0.05;     // progress along the path that counts [m]
};

// Parameters scaled to a robot: the lookahead grows with its size.
TrackerParams default_tracker_params(const models::DiffDriveRobot& robot);

// The measured state of frame B.
struct RobotPose {
  double x_m = 0, y_m = 0, theta_rad = 0;
};

enum class TrackerStatus { kTracking, kReached, kStuck };
const char* to_string(TrackerStatus status);

struct TrackerCommand {
  double left_radps = 0, right_radps = 0;  // wheel rate set points
  double v_mps = 0, omega_radps = 0;       // the twist they realise
  int nearest_segment = 0;                 // segment of the path nearest to the robot
  double cross_track_m = 0;                // distance from the robot to the path [m]
  double progress_m = 0;                   // arc length of the nearest path point [m]
  TrackerStatus status = TrackerStatus::kTracking;
};

class PathTracker {
 public:
  // @throws InputError if the path is invalid (validate_path).
  PathTracker(const models::DiffDriveRobot& robot, PlannedPath path, TrackerParams params);

  // One control period of `dt_s` seconds at time `t_s` from the measured pose.
  TrackerCommand update(const RobotPose& pose, double t_s, double dt_s);

  const PlannedPath& path() const { return path_; }
  const std::vector<double>& arc_length() const { return s_; }  // at each point [m]

  // Nearest point of the path to p, searching segments [first, last]; returns the segment, sets the
  // distance and arc length.
  int nearest(const Vec2& p, int first, int last, double& distance, double& arc) const;

 private:
  double speed_limit_at(double arc, double v_cruise_max) const;

  const models::DiffDriveRobot& robot_;
  PlannedPath path_;
  TrackerParams params_;
  std::vector<double> s_;      // cumulative arc length at each point
  int segment_ = 0;            // current nearest segment (non-decreasing)
  double progress_ = 0;        // arc length of the last nearest point
  double v_cmd_ = 0;           // last commanded linear speed
  double left_cmd_ = 0, right_cmd_ = 0;
  double best_progress_ = 0;
  double last_progress_time_ = 0;
  bool reached_ = false;
};

}  // namespace aplnav::sim
