// A pure-pursuit path-tracking controller for a differential-drive robot: follows a planned polyline,
// drives each segment at its planned speed (slowing ahead of slower segments, in turns where the wheel
// speed limit binds, and towards the goal), respects wheel speed and acceleration limits, stops within
// a tolerance of the goal and notices when it makes no progress. It does not cut corners by more than
// a bound: the lookahead shrinks so that the chord it steers along, from the robot's position (which
// may already be off the path) to the lookahead point, passes every corner on the way within
// `corner_cut_m`, and a corner too sharp for that is taken by stopping on it and turning on the spot
// (the lookahead point waits on such a corner, and the chord to it is shortened in the same way for
// the corners before it). A robot whose heading is still off after a corner swings out, on the way
// back to the path, by about a third of its heading error times the lookahead, which grows with the
// robot's size while the bound stops at 6 cm; so the lookahead also shrinks (down to lookahead_min_m)
// until the lookahead point lies within `corner_cut_m` of the robot's heading line beyond its offset
// from the path. So the robot stays within `cross_track_bound_m` of the path, and a planner that keeps
// planning_clearance_m() free keeps the robot's chassis off every obstacle. Pure computation: it
// knows nothing of MuJoCo, so it runs on any plant.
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
  double goal_tolerance_m = 0.10;     // reached when standing still this close to the last point [m]
  double rotate_in_place_rad = 1.2;   // heading error above which the robot turns on the spot
  double turn_rate_radps = 1.5;       // on-the-spot turn rate (capped by the wheel limit)
  double stuck_time_s = 5.0;          // no progress for this long means stuck
  double stuck_progress_m = 0.05;     // progress along the path that counts [m]
  // The cross-track error the tracker is built to stay within [m]: what a planner adds to the
  // footprint radius (planning_clearance_m). Corners take half of it (corner_cut_m), the robot's lag
  // and wheel limits the rest; above half of it the robot slows down.
  double cross_track_bound_m = 0.05;
  double corner_cut_m = 0.025;        // largest distance from a corner to the chord steered along [m]
  double lookahead_floor_m = 0.1;     // corners needing a shorter lookahead are stop-and-turn corners [m]
  double corner_tolerance_m = 0.01;   // a stop-and-turn corner is reached this close to it [m]
  double heading_tolerance_rad = 0.05;  // the turn on a corner ends within this of the next segment
};

// Parameters scaled to a robot: the lookahead grows with its size, the cross-track bound is
// 20% of its footprint radius, at least 2.5 cm and at most 6 cm.
TrackerParams default_tracker_params(const models::DiffDriveRobot& robot);

// What the clearance keeps beyond the chassis and the cross-track bound [m]: for what the bound's
// design does not see (contact softness, the planner's clearance samples; once 0.6 mm over the bound
// was measured on a SLAM map at a 0.25 m lattice).
inline constexpr double kClearanceSlackM = 0.01;

// The clearance [m] a planner must keep between the path and every obstacle for this robot driven by
// a tracker with `params`: the chassis' circumscribed radius about B (footprint_radius_m, which the
// scene's chassis cylinder has) plus the tracker's cross-track bound plus kClearanceSlackM.
double planning_clearance_m(const models::DiffDriveRobot& robot, const TrackerParams& params);
// The same with default_tracker_params(robot): the default clearance of `aplnav sim` and `teleop`.
double planning_clearance_m(const models::DiffDriveRobot& robot);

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
  double goal_distance_m = 0;              // distance from the robot to the path's last point [m]
  bool turning = false;                    // turning on the spot at a stop-and-turn corner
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
  const TrackerParams& params() const { return params_; }
  // Per point: the heading change there [rad] (0 at both ends), and whether it is a stop-and-turn corner.
  const std::vector<double>& turn_rad() const { return turn_; }
  const std::vector<char>& stop_corner() const { return stop_; }

  // Nearest point of the path to p, searching segments [first, last]; returns the segment, sets the
  // distance and arc length.
  int nearest(const Vec2& p, int first, int last, double& distance, double& arc) const;

 private:
  double speed_limit_at(double arc, double v_cruise_max) const;
  // the arc length of the lookahead point for lookahead L from arc, clamped at the next stop-and-turn
  // corner and shortened so that no corner lies farther than corner_cut_m from the chord from the
  // robot at `pose` (`cross_track` off the path) and the lookahead point not farther than that from the
  // robot's heading line beyond its offset
  double lookahead_arc(double arc, double lookahead, const RobotPose& pose, double cross_track) const;
  Vec2 point_at(double arc) const;

  const models::DiffDriveRobot& robot_;
  PlannedPath path_;
  TrackerParams params_;
  std::vector<double> s_;      // cumulative arc length at each point
  std::vector<double> turn_;   // heading change at each point [rad]
  std::vector<char> stop_;     // stop-and-turn corner at each point
  std::vector<double> corner_speed_;  // the speed a corner is taken at [m/s] (0: stop and turn)
  int stopped_at_ = 0;         // the last stop-and-turn corner reached (point index; 0: none)
  bool turning_ = false;       // turning on the spot there
  double best_turn_error_ = 1e300;  // smallest heading error of the turn on the spot so far [rad]
  bool aiming_ = false;        // turning on the spot towards the lookahead point
  int segment_ = 0;            // current nearest segment (non-decreasing)
  double progress_ = 0;        // arc length of the last nearest point
  double v_cmd_ = 0;           // last commanded linear speed
  double left_cmd_ = 0, right_cmd_ = 0;
  double best_progress_ = 0;
  double last_progress_time_ = 0;
  bool reached_ = false;
};

}  // namespace aplnav::sim
