// Pure pursuit with speed planning for a differential drive.
#include "sim/path_tracker.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>

#include "worlds/errors.h"

namespace aplnav::sim {

double PlannedPath::length_m() const {
  double len = 0;
  for (std::size_t i = 0; i + 1 < points.size(); ++i) len += (points[i + 1] - points[i]).norm();
  return len;
}

double PlannedPath::planned_time_s() const {
  double t = 0;
  for (std::size_t i = 0; i + 1 < points.size() && i < segment_speed_mps.size(); ++i) {
    t += (points[i + 1] - points[i]).norm() / segment_speed_mps[i];
  }
  return t;
}

void validate_path(const PlannedPath& path) {
  if (path.points.size() < 2) {
    throw InputError("planned path has " + std::to_string(path.points.size()) +
                     " point(s); a path needs at least a start and a goal");
  }
  if (path.segment_speed_mps.size() + 1 != path.points.size()) {
    throw InputError("planned path has " + std::to_string(path.points.size()) + " points but " +
                     std::to_string(path.segment_speed_mps.size()) + " segment speeds; give one speed per segment");
  }
  for (std::size_t i = 0; i < path.segment_speed_mps.size(); ++i) {
    const double v = path.segment_speed_mps[i];
    if (!(v > 0) || !std::isfinite(v)) {
      throw InputError("planned path segment " + std::to_string(i) + " has speed " + std::to_string(v) +
                       " m/s; speeds must be positive and finite");
    }
  }
  if (path.length_m() <= 1e-9) throw InputError("planned path has zero length; start and goal coincide");
}

PlannedPath load_planned_path_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError("path file '" + path + "' does not exist or cannot be read");
  PlannedPath p;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    // a spreadsheet's UTF-8 byte-order mark before the first line is not part of it
    if (line_no == 1 && line.compare(0, 3, "\xEF\xBB\xBF") == 0) line.erase(0, 3);
    // skip blanks, comments and a header
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#' || line[first] == 'x') continue;
    double x = 0, y = 0, v = 0;
    char tail = 0;
    const int n = std::sscanf(line.c_str(), " %lf , %lf , %lf %c", &x, &y, &v, &tail);
    if (n != 3) {
      throw InputError(path + ":" + std::to_string(line_no) + ": expected x_m,y_m,speed_mps (three numbers), found '" +
                       line + "'");
    }
    p.points.emplace_back(x, y);
    p.segment_speed_mps.push_back(v);
  }
  if (!p.segment_speed_mps.empty()) p.segment_speed_mps.pop_back();  // the goal starts no segment
  try {
    validate_path(p);
  } catch (const InputError& e) {
    throw InputError(path + ": " + e.what());
  }
  return p;
}

TrackerParams default_tracker_params(const models::DiffDriveRobot& robot) {
  TrackerParams p;
  const double r = robot.footprint_radius_m;
  p.lookahead_min_m = std::max(0.15, 1.2 * r);
  p.goal_tolerance_m = std::clamp(0.4 * r, 0.03, 0.15);
  p.turn_rate_radps = std::min(1.5, 0.5 * robot.max_speed_mps() / (0.5 * robot.track_width_m));
  p.cross_track_bound_m = std::clamp(0.2 * r, 0.025, 0.06);
  p.corner_cut_m = 0.5 * p.cross_track_bound_m;
  p.lookahead_floor_m = std::max(0.05, 0.4 * r);
  p.corner_tolerance_m = 0.2 * p.cross_track_bound_m;
  return p;
}

double planning_clearance_m(const models::DiffDriveRobot& robot, const TrackerParams& params) {
  return robot.footprint_radius_m + params.cross_track_bound_m + kClearanceSlackM;
}

double planning_clearance_m(const models::DiffDriveRobot& robot) {
  return planning_clearance_m(robot, default_tracker_params(robot));
}

const char* to_string(TrackerStatus status) {
  switch (status) {
    case TrackerStatus::kTracking: return "tracking";
    case TrackerStatus::kReached: return "reached";
    case TrackerStatus::kStuck: return "stuck";
  }
  return "?";
}

namespace {

// drops zero-length segments, keeping the speed of the segment that follows
PlannedPath without_repeats(PlannedPath path) {
  PlannedPath out;
  out.points.push_back(path.points.front());
  for (std::size_t i = 1; i < path.points.size(); ++i) {
    if ((path.points[i] - out.points.back()).norm() < 1e-9) continue;
    out.points.push_back(path.points[i]);
    out.segment_speed_mps.push_back(path.segment_speed_mps[i - 1]);
  }
  return out;
}


}  // namespace

PathTracker::PathTracker(const models::DiffDriveRobot& robot, PlannedPath path, TrackerParams params)
    : robot_(robot), params_(params) {
  validate_path(path);
  path_ = without_repeats(std::move(path));
  const std::size_t n = path_.points.size();
  s_.assign(n, 0.0);
  for (std::size_t i = 1; i < n; ++i) s_[i] = s_[i - 1] + (path_.points[i] - path_.points[i - 1]).norm();

  // corners: the heading change, and the lookahead that keeps the chord within corner_cut_m of the
  // corner (L / 2 sin(turn / 2) at most, wherever the corner lies on a chord of length L); a corner that
  // needs less than lookahead_floor_m is a stop-and-turn corner, the others are taken at the speed at
  // which the default lookahead would be that short
  turn_.assign(n, 0.0);
  stop_.assign(n, 0);
  corner_speed_.assign(n, std::numeric_limits<double>::infinity());
  auto heading_change = [&](std::size_t from, std::size_t to) {
    const Vec2 u = path_.points[from + 1] - path_.points[from], w = path_.points[to + 1] - path_.points[to];
    return std::atan2(std::abs(u.x() * w.y() - u.y() * w.x()), u.dot(w));
  };
  // the angular acceleration a turn may use: half what the wheels' acceleration limit gives
  const double angular = robot_.max_accel_mps2 / robot_.track_width_m;
  for (std::size_t j = 1; j + 1 < n; ++j) {
    turn_[j] = heading_change(j - 1, j);
    if (turn_[j] < 1e-9) continue;
    // the turn counted with the corners that follow within the floor lookahead (a lattice path turns
    // 45 degrees as 27 + 18 within a step)
    double turn = turn_[j];
    for (std::size_t k = j + 1; k + 1 < n && s_[k] - s_[j] < params_.lookahead_floor_m; ++k) {
      turn = std::max(turn, heading_change(j - 1, k));
    }
    const double cap = 2 * params_.corner_cut_m / std::sin(0.5 * std::min(turn, M_PI));
    if (cap < params_.lookahead_floor_m) {
      stop_[j] = 1;
      corner_speed_[j] = 0.0;
    } else {
      // slow enough for the lookahead (L / t_L, halved) and for the turn rate to build up within the
      // corner cut: v^2 kappa / angular <= cut with kappa about turn / cap
      corner_speed_[j] = std::min(0.5 * cap / params_.lookahead_time_s,
                                  std::sqrt(params_.corner_cut_m * angular * cap / turn));
    }
  }
}

Vec2 PathTracker::point_at(double arc) const {
  if (arc >= s_.back()) return path_.points.back();
  if (arc <= 0) return path_.points.front();
  const int j = static_cast<int>(std::upper_bound(s_.begin(), s_.end(), arc) - s_.begin()) - 1;
  const double u = (arc - s_[j]) / (s_[j + 1] - s_[j]);
  return path_.points[j] + u * (path_.points[j + 1] - path_.points[j]);
}

int PathTracker::nearest(const Vec2& p, int first, int last, double& distance, double& arc) const {
  int best = first;
  distance = 1e300;
  for (int j = first; j <= last; ++j) {
    const Vec2& a = path_.points[j];
    const Vec2 d = path_.points[j + 1] - a;
    const double len = s_[j + 1] - s_[j];
    const double u = std::clamp((p - a).dot(d) / (len * len), 0.0, 1.0);
    const double dist = (a + u * d - p).norm();
    if (dist < distance - 1e-12) {
      distance = dist;
      arc = s_[j] + u * len;
      best = j;
    }
  }
  return best;
}

double PathTracker::speed_limit_at(double arc, double v_cruise_max) const {
  // the planned speed here, and braking for slower segments and corners ahead and for stop-and-turn
  // corners (stopping half the corner tolerance before them)
  const double a = 0.5 * robot_.max_accel_mps2;  // what the wheel steps leave for the speed
  double v = std::min(path_.segment_speed_mps[segment_], v_cruise_max);
  const double horizon = v_cruise_max * v_cruise_max / (2 * a) + 1e-6;
  const int last = static_cast<int>(path_.points.size()) - 1;
  for (int j = segment_ + 1; j < last && s_[j] - arc < horizon; ++j) {
    const double ahead = std::max(0.0, s_[j] - arc);
    const double vj = std::min(path_.segment_speed_mps[j], v_cruise_max);
    v = std::min(v, std::sqrt(vj * vj + 2 * a * ahead));
    if (stop_[j]) {
      if (j <= stopped_at_) continue;  // stood on and turned: drive on
      v = std::min(v, std::sqrt(2 * a * std::max(0.0, ahead - 0.5 * params_.corner_tolerance_m)));
      break;  // the robot stops there: nothing beyond matters yet
    }
    v = std::min(v, std::sqrt(corner_speed_[j] * corner_speed_[j] + 2 * a * ahead));
  }
  return v;
}

double PathTracker::lookahead_arc(double arc, double lookahead, const RobotPose& pose, double cross_track) const {
  const int last = static_cast<int>(path_.points.size()) - 1;
  double target = std::min(arc + lookahead, s_.back());
  // the next stop-and-turn corner holds the lookahead point until the robot stands on it (and the
  // corners before it still shorten the chord to it)
  for (int j = std::max(1, segment_); j < last && s_[j] < target; ++j) {
    if (stop_[j] && j > stopped_at_) {
      target = s_[j];
      break;
    }
  }
  // shorten until the chord from the robot (not from its nearest path point: a robot already off the
  // path would cut the corner by its offset on top) passes every corner on the way within corner_cut_m,
  // and, down to lookahead_min_m, the lookahead point lies within corner_cut_m of the robot's heading
  // line beyond the robot's own offset: from offset e and heading error phi, pure pursuit with lookahead
  // L swings out by up to about sqrt(e^2 + (e + phi L)^2), so a robot still turning after a corner
  // would overshoot by phi L with the full lookahead
  const Vec2 p(pose.x_m, pose.y_m);
  const Vec2 left(-std::sin(pose.theta_rad), std::cos(pose.theta_rad));
  for (int iteration = 0; iteration < 30; ++iteration) {
    const Vec2 to = point_at(target);
    const Vec2 d = to - p;
    const double len2 = d.squaredNorm();
    double worst = target - arc > params_.lookahead_min_m ? std::abs(d.dot(left)) - cross_track : 0.0;
    for (int j = std::max(1, segment_); j < last && s_[j] < target; ++j) {
      if (s_[j] <= arc || turn_[j] < 1e-9) continue;
      const Vec2& q = path_.points[j];
      const double u = len2 > 0 ? std::clamp((q - p).dot(d) / len2, 0.0, 1.0) : 0.0;
      worst = std::max(worst, (p + u * d - q).norm());
    }
    if (worst <= params_.corner_cut_m) break;
    const double shorter = arc + 0.8 * (target - arc);
    if (shorter - arc < params_.lookahead_floor_m) {
      target = std::min(target, arc + params_.lookahead_floor_m);
      break;
    }
    target = shorter;
  }
  return target;
}

TrackerCommand PathTracker::update(const RobotPose& pose, double t_s, double dt_s) {
  TrackerCommand cmd;
  const Vec2 p(pose.x_m, pose.y_m);
  const int last = static_cast<int>(path_.points.size()) - 2;
  const double total = s_.back();
  const double r = robot_.wheel_radius_m;
  const double half_track = 0.5 * robot_.track_width_m;
  const double wheel_max = robot_.wheel_speed_limit_radps;
  const double v_wheel_max = wheel_max * r;
  const double a_max = robot_.max_accel_mps2;
  const double a_speed = 0.5 * a_max;  // the speed's share of the wheels' acceleration

  // the next stop-and-turn corner not yet stood on (the goal if none)
  int next_stop = last + 1;
  for (int j = std::max(stopped_at_ + 1, 1); j <= last; ++j) {
    if (stop_[j]) {
      next_stop = j;
      break;
    }
  }

  // nearest path point, searching forward from the current segment within a window that ends at the
  // next stop-and-turn corner
  int window_end = segment_;
  const double arc_now = std::max(progress_, s_[segment_]);
  const double window = 2.0 + params_.lookahead_min_m + params_.lookahead_time_s * v_wheel_max;
  while (window_end < next_stop - 1 && s_[window_end + 1] < arc_now + window) ++window_end;
  double dist = 0, arc = 0;
  segment_ = nearest(p, segment_, window_end, dist, arc);
  cmd.nearest_segment = segment_;
  cmd.cross_track_m = dist;
  cmd.progress_m = arc;
  progress_ = arc;

  // progress watchdog (turning on a corner counts as progress)
  if (arc > best_progress_ + params_.stuck_progress_m) {
    best_progress_ = arc;
    last_progress_time_ = t_s;
  }
  const Vec2 goal = path_.points.back();
  const double d_goal = (goal - p).norm();
  cmd.goal_distance_m = d_goal;
  // reached within half the goal tolerance, so that stopping ends within it; a robot that stands
  // farther than the tolerance (it slid or was pushed) drives back
  if (!reached_ && d_goal <= 0.5 * params_.goal_tolerance_m && arc >= total - params_.goal_tolerance_m - 1e-9) {
    reached_ = true;
  } else if (reached_ && d_goal > params_.goal_tolerance_m) {
    reached_ = false;
  }

  // on a stop-and-turn corner (along the path within the corner tolerance, and within half the
  // cross-track bound of it): turn on the spot towards the next segment
  if (!reached_ && next_stop <= last && s_[next_stop] - arc <= params_.corner_tolerance_m &&
      (path_.points[next_stop] - p).norm() <= 0.5 * params_.cross_track_bound_m) {
    stopped_at_ = next_stop;
    turning_ = true;
    // from here on the robot is on the segment after the corner (which may run back along the one
    // before it: a goal behind its vertex)
    segment_ = std::max(segment_, stopped_at_);
    progress_ = std::max(progress_, s_[stopped_at_]);
    best_turn_error_ = 1e300;
  }

  double v_target = 0, omega_target = 0;
  if (!reached_ && turning_) {
    const Vec2 dir = path_.points[stopped_at_ + 1] - path_.points[stopped_at_];
    const double error = std::remainder(std::atan2(dir.y(), dir.x()) - pose.theta_rad, 2 * M_PI);
    if (std::abs(error) <= params_.heading_tolerance_rad) {
      turning_ = false;
    } else {
      // as fast as the turn rate allows and slow enough to stop on the heading (half the angular
      // deceleration the wheels can give)
      const double alpha = a_max / robot_.track_width_m;
      omega_target = std::copysign(std::min(params_.turn_rate_radps, std::sqrt(2 * alpha * std::abs(error))), error);
      if (std::abs(error) < best_turn_error_ - 0.05) {
        best_turn_error_ = std::abs(error);
        last_progress_time_ = t_s;
      }
    }
  }
  if (!reached_ && !turning_) {
    // lookahead point at arc + L (shortened at corners, held at a stop-and-turn corner), in the robot frame
    const double lookahead = params_.lookahead_min_m + params_.lookahead_time_s * std::abs(v_cmd_);
    const double s_target = lookahead_arc(arc, lookahead, pose, dist);
    const bool at_stop = next_stop <= last && s_target >= s_[next_stop] - 1e-9;
    const Vec2 target = s_target >= total ? goal : point_at(s_target);
    const Vec2 delta = target - p;
    const double c = std::cos(pose.theta_rad), s = std::sin(pose.theta_rad);
    const double xr = c * delta.x() + s * delta.y(), yr = -s * delta.x() + c * delta.y();
    const double ld = std::hypot(xr, yr);
    const double alpha = std::atan2(yr, xr);

    // the arc to the lookahead point strays from the chord by its sagitta ld/2 tan(alpha/2): facing
    // so far off that it exceeds the corner cut (after a corner, at the start), turn on the spot
    // first, until the heading is within the tolerance or the sagitta within a quarter of the cut
    const double sagitta = 0.5 * ld * std::tan(0.5 * std::min(std::abs(alpha), 3.0));
    if (ld > 3 * params_.corner_tolerance_m && sagitta > params_.corner_cut_m) aiming_ = true;
    if (aiming_ && (std::abs(alpha) <= params_.heading_tolerance_rad || sagitta <= 0.25 * params_.corner_cut_m ||
                    ld <= 3 * params_.corner_tolerance_m)) {
      aiming_ = false;
    }
    if (aiming_ || (std::abs(alpha) > params_.rotate_in_place_rad && ld > 1e-6)) {
      // facing away: turn on the spot, slowing down to stop on the heading
      const double angular = a_max / robot_.track_width_m;
      v_target = 0;
      omega_target = std::copysign(std::min(params_.turn_rate_radps, std::sqrt(2 * angular * std::abs(alpha))), alpha);
      if (std::abs(alpha) < best_turn_error_ - 0.05) {
        best_turn_error_ = std::abs(alpha);
        last_progress_time_ = t_s;
      }
    } else {
      best_turn_error_ = 1e300;
      // pure pursuit: the arc through the lookahead point (straight on when a held point is all but
      // reached); speed from the plan, the wheel limit in the turn, braking for corners and the goal,
      // a lookahead shortened for corners, and slower when off the path by more than half the bound
      const double kappa = ld > 3 * params_.corner_tolerance_m ? 2 * std::sin(alpha) / ld : 0.0;
      double v = speed_limit_at(arc, v_wheel_max);
      v = std::min(v, v_wheel_max / (1 + std::abs(kappa) * half_track));
      const double brake = std::max(0.0, std::max(total - arc, d_goal) - 0.25 * params_.goal_tolerance_m);
      v = std::min(v, std::sqrt(2 * a_speed * brake));
      if (!at_stop && s_target < std::min(arc + lookahead, total) - 1e-9) {
        v = std::min(v, std::max(0.05, (s_target - arc) / params_.lookahead_time_s));
      }
      const double half_bound = 0.5 * params_.cross_track_bound_m;
      if (dist > half_bound) v *= std::max(0.25, (params_.cross_track_bound_m - dist) / half_bound);
      // the commanded speed ramps, so the turn rate follows the ramped speed
      const double v_ramped = std::clamp(v, v_cmd_ - a_speed * dt_s, v_cmd_ + a_speed * dt_s);
      omega_target = kappa * v_ramped;
      v_target = v_ramped;
    }
  }

  // wheel set points within the speed limit (keeping the curvature) and the acceleration limit: half
  // of each wheel's step for the change of speed (so braking for a corner is not eaten up by
  // steering: the speed plans with half the acceleration limit), the rest for the change of turn rate
  double left = (v_target - half_track * omega_target) / r;
  double right = (v_target + half_track * omega_target) / r;
  const double peak = std::max(std::abs(left), std::abs(right));
  if (peak > wheel_max) {
    left *= wheel_max / peak;
    right *= wheel_max / peak;
  }
  const double dw = a_max / r * dt_s;
  const double v_prev = 0.5 * r * (left_cmd_ + right_cmd_), omega_prev = r * (right_cmd_ - left_cmd_) / robot_.track_width_m;
  const double dv = std::clamp(0.5 * r * (left + right) - v_prev, -0.5 * r * dw, 0.5 * r * dw);
  const double domega_max = (r * dw - std::abs(dv)) / half_track;
  const double omega = std::clamp(r * (right - left) / robot_.track_width_m, omega_prev - domega_max, omega_prev + domega_max);
  left = (v_prev + dv - half_track * omega) / r;
  right = (v_prev + dv + half_track * omega) / r;
  left_cmd_ = left;
  right_cmd_ = right;
  v_cmd_ = 0.5 * r * (left + right);

  cmd.left_radps = left;
  cmd.right_radps = right;
  cmd.v_mps = v_cmd_;
  cmd.omega_radps = r * (right - left) / robot_.track_width_m;
  cmd.turning = turning_;
  if (reached_) {
    cmd.status = TrackerStatus::kReached;
  } else if (t_s - last_progress_time_ > params_.stuck_time_s) {
    cmd.status = TrackerStatus::kStuck;
  }
  return cmd;
}

}  // namespace aplnav::sim
