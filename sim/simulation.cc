// Path execution in MuJoCo.
#include "sim/simulation.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <utility>

#include "sim/scene_builder.h"
#include "worlds/errors.h"

namespace aplnav::sim {

const char* to_string(Outcome outcome) {
  switch (outcome) {
    case Outcome::kReached: return "reached";
    case Outcome::kCollision: return "collision";
    case Outcome::kStuck: return "stuck";
    case Outcome::kTimeout: return "timeout";
  }
  return "?";
}

namespace {

int require_id(const mjModel& m, mjtObj type, const char* name, const std::string& xml) {
  const int id = mj_name2id(&m, type, name);
  if (id < 0) {
    throw InputError(xml + ": the scene has no " + std::string(mju_type2Str(type)) + " '" + name +
                     "'; build scenes with aplnav's scene builder (sim::write_scene)");
  }
  return id;
}

}  // namespace

Simulation::Simulation(const std::string& scene_xml, const models::DiffDriveRobot& robot)
    : Simulation(load_shared_mjcf(scene_xml), robot, scene_xml) {}

Simulation::Simulation(SharedModel model, const models::DiffDriveRobot& robot, const std::string& scene_xml)
    : robot_(robot), model_(std::move(model)) {
  APLNAV_DEMAND(model_ != nullptr);
  data_ = make_data(*model_);
  const mjModel& m = *model_;
  const int root = require_id(m, mjOBJ_JOINT, "robot_root", scene_xml);
  root_qpos_ = m.jnt_qposadr[root];
  root_dof_ = m.jnt_dofadr[root];
  left_dof_ = m.jnt_dofadr[require_id(m, mjOBJ_JOINT, "wheel_left", scene_xml)];
  right_dof_ = m.jnt_dofadr[require_id(m, mjOBJ_JOINT, "wheel_right", scene_xml)];
  left_act_ = require_id(m, mjOBJ_ACTUATOR, "wheel_left", scene_xml);
  right_act_ = require_id(m, mjOBJ_ACTUATOR, "wheel_right", scene_xml);
  chassis_geom_ = require_id(m, mjOBJ_GEOM, "robot_chassis", scene_xml);
}

void Simulation::reset(double x_m, double y_m, double theta_rad) {
  mjData& d = *data_;
  mj_resetData(model_.get(), &d);
  d.qpos[root_qpos_ + 0] = x_m;
  d.qpos[root_qpos_ + 1] = y_m;
  d.qpos[root_qpos_ + 2] = 0.0005;  // resting on wheels and caster
  d.qpos[root_qpos_ + 3] = std::cos(0.5 * theta_rad);
  d.qpos[root_qpos_ + 4] = 0;
  d.qpos[root_qpos_ + 5] = 0;
  d.qpos[root_qpos_ + 6] = std::sin(0.5 * theta_rad);
  mj_forward(model_.get(), &d);
}

RobotPose Simulation::pose() const {
  const mjtNum* q = data_->qpos + root_qpos_;
  RobotPose p;
  p.x_m = q[0];
  p.y_m = q[1];
  p.theta_rad = std::atan2(2 * (q[3] * q[6] + q[4] * q[5]), 1 - 2 * (q[5] * q[5] + q[6] * q[6]));
  return p;
}

bool Simulation::in_collision() const {
  const mjData& d = *data_;
  const mjModel& m = *model_;
  for (int i = 0; i < d.ncon; ++i) {
    const mjContact& c = d.contact[i];
    const int other = c.geom1 == chassis_geom_ ? c.geom2 : c.geom2 == chassis_geom_ ? c.geom1 : -1;
    if (other >= 0 && (m.geom_conaffinity[other] & kObstacleBit)) return true;
  }
  return false;
}

void Simulation::step_open_loop(double left_radps, double right_radps, long steps) {
  mjData& d = *data_;
  for (long i = 0; i < steps; ++i) {
    d.ctrl[left_act_] = left_radps;
    d.ctrl[right_act_] = right_radps;
    mj_step(model_.get(), &d);
  }
}

void Simulation::replay(const std::vector<std::array<double, 2>>& controls) {
  mjData& d = *data_;
  for (const auto& c : controls) {
    d.ctrl[left_act_] = c[0];
    d.ctrl[right_act_] = c[1];
    mj_step(model_.get(), &d);
  }
}

RunResult Simulation::run(const PlannedPath& path, const RunOptions& options) {
  validate_path(path);
  const TrackerParams params = options.tracker_defaults ? default_tracker_params(robot_) : options.tracker;
  PathTracker tracker(robot_, path, params);
  const PlannedPath& p = tracker.path();

  // start at the first point facing the first segment
  const Vec2 dir = p.points[1] - p.points[0];
  reset(p.points[0].x(), p.points[0].y(), std::atan2(dir.y(), dir.x()));

  RunResult result;
  RunSummary& sum = result.summary;
  sum.planned_time_s = p.planned_time_s();
  sum.goal_tolerance_m = params.goal_tolerance_m;
  sum.cross_track_bound_m = params.cross_track_bound_m;
  sum.path_length_m = p.length_m();
  sum.segment_time_s.assign(p.segment_speed_mps.size(), 0.0);
  const double dt = model_->opt.timestep;
  const double max_time = options.max_time_s > 0 ? options.max_time_s : 2 * sum.planned_time_s + 30;
  const long log_every = std::max(1L, std::lround(options.log_period_s / dt));
  mjData& d = *data_;

  // the loop: measure, control, step, log
  bool colliding = false;
  double cross_sum = 0;
  RobotPose last = pose();
  TrackerCommand cmd;
  bool done = false;
  while (!done) {
    const RobotPose now = pose();
    sum.driven_distance_m += std::hypot(now.x_m - last.x_m, now.y_m - last.y_m);
    last = now;
    cmd = tracker.update(now, d.time, dt);
    d.ctrl[left_act_] = cmd.left_radps;
    d.ctrl[right_act_] = cmd.right_radps;

    // bookkeeping for this state
    sum.cross_track_max_m = std::max(sum.cross_track_max_m, cmd.cross_track_m);
    cross_sum += cmd.cross_track_m;
    sum.segment_time_s[cmd.nearest_segment] += dt;
    const bool hit = in_collision();
    if (hit && !colliding) ++sum.collisions;
    if (hit) sum.collision_time_s += dt;
    colliding = hit;

    // outcome checks: at the goal and standing still, collision, stuck, out of time
    const double v = std::hypot(d.qvel[root_dof_], d.qvel[root_dof_ + 1]);
    if (cmd.status == TrackerStatus::kReached && cmd.goal_distance_m <= params.goal_tolerance_m && v < 0.01 &&
        std::abs(cmd.left_radps) + std::abs(cmd.right_radps) < 1e-9) {
      sum.outcome = Outcome::kReached;
      done = true;
    } else if (hit && options.stop_on_collision) {
      sum.outcome = Outcome::kCollision;
      done = true;
    } else if (cmd.status == TrackerStatus::kStuck) {
      sum.outcome = Outcome::kStuck;
      done = true;
    } else if (d.time >= max_time) {
      sum.outcome = Outcome::kTimeout;
      done = true;
    }

    // log at the period, and the final state
    if (sum.steps % log_every == 0 || done) {
      TrajectorySample s;
      s.t_s = d.time;
      s.x_m = now.x_m;
      s.y_m = now.y_m;
      s.theta_rad = now.theta_rad;
      s.v_mps = d.qvel[root_dof_] * std::cos(now.theta_rad) + d.qvel[root_dof_ + 1] * std::sin(now.theta_rad);
      s.omega_radps = d.qvel[root_dof_ + 5];
      s.wheel_left_radps = d.qvel[left_dof_];
      s.wheel_right_radps = d.qvel[right_dof_];
      s.path_index = cmd.nearest_segment;
      s.cross_track_m = cmd.cross_track_m;
      result.trajectory.push_back(s);
    }
    if (done) break;
    if (options.record_controls) result.controls.push_back({cmd.left_radps, cmd.right_radps});
    mj_step(model_.get(), &d);
    ++sum.steps;
  }

  sum.executed_time_s = d.time;
  sum.cross_track_mean_m = cross_sum / static_cast<double>(sum.steps + 1);
  sum.goal_error_m = (p.points.back() - Vec2(last.x_m, last.y_m)).norm();
  sum.mujoco_warnings = data_warnings(d);
  return result;
}

void write_trajectory_csv(const std::vector<TrajectorySample>& trajectory, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw InputError("cannot write trajectory '" + path + "'");
  out << "t_s,x_m,y_m,theta_rad,v_mps,omega_radps,wheel_left_radps,wheel_right_radps,path_index,cross_track_m\n";
  char line[256];
  for (const auto& s : trajectory) {
    std::snprintf(line, sizeof line, "%.3f,%.4f,%.4f,%.4f,%.4f,%.4f,%.3f,%.3f,%d,%.4f\n", s.t_s, s.x_m, s.y_m,
                  s.theta_rad, s.v_mps, s.omega_radps, s.wheel_left_radps, s.wheel_right_radps, s.path_index,
                  s.cross_track_m);
    out << line;
  }
  if (!out) throw InputError("failed writing trajectory '" + path + "'");
}

std::vector<TrajectorySample> read_trajectory_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError("trajectory '" + path + "' does not exist or cannot be read");
  std::vector<TrajectorySample> out;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line_no == 1 && line.rfind("t_s,", 0) == 0) continue;
    if (line.empty()) continue;
    TrajectorySample s;
    const int n = std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%d,%lf", &s.t_s, &s.x_m, &s.y_m,
                              &s.theta_rad, &s.v_mps, &s.omega_radps, &s.wheel_left_radps, &s.wheel_right_radps,
                              &s.path_index, &s.cross_track_m);
    if (n != 10) {
      throw InputError(path + ":" + std::to_string(line_no) +
                       ": expected 10 comma-separated numbers (t_s,x_m,y_m,theta_rad,v_mps,omega_radps,"
                       "wheel_left_radps,wheel_right_radps,path_index,cross_track_m)");
    }
    out.push_back(s);
  }
  return out;
}

}  // namespace aplnav::sim
