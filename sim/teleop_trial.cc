// Teleoperation trials: the control loop, the JSON Lines recorder, the log reader and replay.
#include "sim/teleop_trial.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <thread>

#include "worlds/errors.h"
#include "worlds/input_file.h"

namespace aplnav::sim {

namespace {

constexpr const char* kFormat = "aplnav-teleop-trial";
constexpr int kVersion = 1;

std::string utc_now() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t t = std::chrono::system_clock::to_time_t(now);
  std::tm tm{};
  gmtime_r(&t, &tm);
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday,
                tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>(ms));
  return buf;
}

// The body twist of the robot's free joint, measured.
struct Measured {
  double v_mps = 0, omega_radps = 0, left_radps = 0, right_radps = 0;
};

class Probe {
 public:
  explicit Probe(const mjModel& m) {
    root_dof_ = m.jnt_dofadr[mj_name2id(&m, mjOBJ_JOINT, "robot_root")];
    left_dof_ = m.jnt_dofadr[mj_name2id(&m, mjOBJ_JOINT, "wheel_left")];
    right_dof_ = m.jnt_dofadr[mj_name2id(&m, mjOBJ_JOINT, "wheel_right")];
  }
  Measured measure(const mjData& d, double theta) const {
    Measured out;
    out.v_mps = d.qvel[root_dof_] * std::cos(theta) + d.qvel[root_dof_ + 1] * std::sin(theta);
    out.omega_radps = d.qvel[root_dof_ + 5];
    out.left_radps = d.qvel[left_dof_];
    out.right_radps = d.qvel[right_dof_];
    return out;
  }

 private:
  int root_dof_ = 0, left_dof_ = 0, right_dof_ = 0;
};

nlohmann::ordered_json state_line(long step, double t, const RobotPose& p, const Measured& m) {
  nlohmann::ordered_json j;
  j["type"] = "state";
  j["step"] = step;
  j["t_s"] = t;
  j["x_m"] = p.x_m;
  j["y_m"] = p.y_m;
  j["theta_rad"] = p.theta_rad;
  j["v_mps"] = m.v_mps;
  j["omega_radps"] = m.omega_radps;
  j["wheel_left_radps"] = m.left_radps;
  j["wheel_right_radps"] = m.right_radps;
  return j;
}

}  // namespace

TrialRecorder::TrialRecorder(const std::string& path, bool background) : path_(path), background_(background) {
  // a torn last line of an earlier trial gets its newline, so that the next header starts a line
  bool needs_newline = false;
  if (std::FILE* existing = std::fopen(path.c_str(), "rb")) {
    if (std::fseek(existing, -1, SEEK_END) == 0) needs_newline = std::fgetc(existing) != '\n';
    std::fclose(existing);
  }
  file_ = std::fopen(path.c_str(), "ab");
  if (!file_) throw InputError("cannot open trial log '" + path + "' for appending");
  if (needs_newline) std::fputc('\n', file_);
  if (background_) writer_ = std::thread([this] { writer_loop(); });
}

TrialRecorder::~TrialRecorder() {
  try {
    close();
  } catch (const InputError&) {
    // reported by close() to a caller that asks
  }
}

void TrialRecorder::write(const nlohmann::ordered_json& line) {
  const std::string text = line.dump() + "\n";
  if (background_) {
    pending_ += text;
  } else {
    std::fwrite(text.data(), 1, text.size(), file_);
  }
}

void TrialRecorder::flush() {
  if (!background_) {
    if (std::fflush(file_) != 0 || std::ferror(file_)) throw InputError("failed writing trial log '" + path_ + "'");
    return;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  if (failed_) throw InputError("failed writing trial log '" + path_ + "'");
  handed_ += pending_;
  pending_.clear();
  ++handed_count_;
  handed_cv_.notify_one();
}

void TrialRecorder::writer_loop() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    handed_cv_.wait(lock, [&] { return written_count_ < handed_count_ || closing_; });
    if (written_count_ == handed_count_ && closing_) return;
    // write outside the lock, so that flush() never waits for the disk
    std::string text;
    text.swap(handed_);
    const long count = handed_count_;
    lock.unlock();
    std::fwrite(text.data(), 1, text.size(), file_);
    const bool ok = std::fflush(file_) == 0 && !std::ferror(file_);
    lock.lock();
    if (!ok) failed_ = true;
    written_count_ = count;
    written_cv_.notify_all();
  }
}

void TrialRecorder::wait_written() {
  if (!background_) return;
  std::unique_lock<std::mutex> lock(mutex_);
  const long count = handed_count_;
  written_cv_.wait(lock, [&] { return written_count_ >= count; });
  if (failed_) throw InputError("failed writing trial log '" + path_ + "'");
}

void TrialRecorder::close() {
  if (!file_) return;
  bool failed = false;
  if (background_) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      handed_ += pending_;
      pending_.clear();
      ++handed_count_;
      closing_ = true;
      handed_cv_.notify_one();
    }
    writer_.join();
    failed = failed_;
  } else {
    failed = std::fflush(file_) != 0 || std::ferror(file_);
  }
  failed = std::fclose(file_) != 0 || failed;
  file_ = nullptr;
  if (failed) throw InputError("failed writing trial log '" + path_ + "'");
}

TrialResult run_trial(Simulation& sim, const models::DiffDriveRobot& robot, CommandSource& source,
                      const TrialTask& task, const TrialOptions& options, nlohmann::ordered_json header,
                      TrialRecorder* recorder, const std::function<bool(const TrialFrame&)>& observer) {
  const mjModel& m = sim.model();
  mjData& d = sim.data();
  const double dt = m.opt.timestep;
  const long state_every = std::max(1L, std::lround(options.state_period_s / dt));
  const long flush_every = std::max(1L, std::lround(options.flush_period_s / dt));
  const Probe probe(m);

  // the header: what the caller knows plus the trial's own settings
  header["type"] = "header";
  header["format"] = kFormat;
  header["version"] = kVersion;
  header["start_time"] = utc_now();
  header["source"] = source.describe();
  header["real_time"] = source.real_time();
  header["timestep_s"] = dt;
  header["state_period_s"] = static_cast<double>(state_every) * dt;
  header["start"] = {task.start.x(), task.start.y(), task.start_theta_rad};
  header["goal"] = {task.goal.x(), task.goal.y()};
  header["goal_tolerance_m"] = task.goal_tolerance_m;
  header["key_v_mps"] = options.keys.v_mps;
  header["key_omega_radps"] = options.keys.omega_radps;
  header["wheel_speed_limit_radps"] = robot.wheel_speed_limit_radps;
  header["max_accel_mps2"] = robot.max_accel_mps2;
  // move the type first so that the line reads well
  nlohmann::ordered_json head;
  head["type"] = "header";
  for (auto it = header.begin(); it != header.end(); ++it) head[it.key()] = it.value();
  if (recorder) {
    recorder->write(head);
    recorder->flush();
  }

  sim.reset(task.start.x(), task.start.y(), task.start_theta_rad);
  TwistLimiter limiter(robot);
  TrialResult result;
  Twist requested;
  bool first = true, colliding = false;
  RobotPose last = sim.pose();
  const auto wall0 = std::chrono::steady_clock::now();
  auto last_flush_wall = wall0;
  long step = 0;
  for (;;) {
    const double t = static_cast<double>(step) * dt;
    const RobotPose pose = sim.pose();
    result.driven_m += std::hypot(pose.x_m - last.x_m, pose.y_m - last.y_m);
    last = pose;
    const double to_goal = (Vec2(pose.x_m, pose.y_m) - task.goal).norm();

    // collisions as episodes of chassis-obstacle contact
    const bool hit = sim.in_collision();
    if (hit != colliding) {
      if (hit) ++result.collisions;
      nlohmann::ordered_json c;
      c["type"] = "collision";
      c["step"] = step;
      c["t_s"] = t;
      c["x_m"] = pose.x_m;
      c["y_m"] = pose.y_m;
      c["event"] = hit ? "begin" : "end";
      if (recorder) recorder->write(c);
      colliding = hit;
    }
    if (hit) result.collision_time_s += dt;

    // the observer, the source, and the end conditions
    TrialFrame frame{step, t, pose, to_goal, result.driven_m, result.collisions, limiter.current(), false};
    if (source.real_time()) {
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
      frame.behind_real_time = wall - t > dt;
    }
    const bool keep = !observer || observer(frame);
    const SourceCommand cmd = source.poll(t);
    std::string outcome;
    if (options.end_at_goal && to_goal <= task.goal_tolerance_m) {
      outcome = "reached";
      result.time_to_goal_s = t;
    } else if (options.end_at_collision && hit) {
      outcome = "collision";
    } else if (!keep || cmd.end) {
      outcome = keep && !cmd.outcome.empty() ? cmd.outcome : "ended";
    } else if (t >= options.max_time_s) {
      outcome = "timeout";
    }

    // the state at the period and at the end
    if (step % state_every == 0 || !outcome.empty()) {
      if (recorder) recorder->write(state_line(step, t, pose, probe.measure(d, pose.theta_rad)));
      ++result.states;
    }
    if (!outcome.empty()) {
      result.outcome = outcome;
      result.final_pose = pose;
      result.distance_to_goal_m = to_goal;
      break;
    }

    // a changed request is a command, effective from this step
    if (first || !(cmd.twist == requested)) {
      requested = cmd.twist;
      first = false;
      nlohmann::ordered_json c;
      c["type"] = "command";
      c["step"] = step;
      c["t_s"] = t;
      c["v_mps"] = requested.v_mps;
      c["omega_radps"] = requested.omega_radps;
      c["cause"] = cmd.cause;
      if (recorder) recorder->write(c);
      ++result.commands;
    }

    // limit and step
    double left = 0, right = 0;
    limiter.update(requested, dt, left, right);
    sim.step_open_loop(left, right, 1);
    ++step;

    // real time: wait for the wall clock; flush by simulated and by wall-clock time
    const auto now = std::chrono::steady_clock::now();
    if (source.real_time()) {
      const auto due = wall0 + std::chrono::duration<double>(static_cast<double>(step) * dt);
      if (due > now) std::this_thread::sleep_until(due);
    }
    if (recorder && (step % flush_every == 0 ||
                     std::chrono::duration<double>(now - last_flush_wall).count() >= options.flush_period_s)) {
      recorder->flush();
      last_flush_wall = now;
    }
  }

  // the outcome line closes the trial
  result.steps = step;
  result.time_s = static_cast<double>(step) * dt;
  if (recorder) {
    nlohmann::ordered_json o;
    o["type"] = "outcome";
    o["outcome"] = result.outcome;
    o["step"] = step;
    o["t_s"] = result.time_s;
    o["time_to_goal_s"] = result.time_to_goal_s >= 0 ? nlohmann::ordered_json(result.time_to_goal_s) : nullptr;
    o["final"] = {result.final_pose.x_m, result.final_pose.y_m, result.final_pose.theta_rad};
    o["distance_to_goal_m"] = result.distance_to_goal_m;
    o["driven_m"] = result.driven_m;
    o["collisions"] = result.collisions;
    o["collision_time_s"] = result.collision_time_s;
    o["commands"] = result.commands;
    o["mujoco_warnings"] = data_warnings(d);
    recorder->write(o);
    recorder->flush();
  }
  return result;
}

nlohmann::ordered_json trial_header(const World& world, const TrialSetupRecord& setup) {
  const auto absolute = [](const std::string& p) {
    return p.empty() ? p : std::filesystem::absolute(p).lexically_normal().string();
  };
  nlohmann::ordered_json header;
  header["participant"] = setup.participant;
  header["world"] = world.name;
  header["world_dir"] = absolute(world.dir);  // what older aplnav reads
  header["world_file"] = absolute(world.source_file());
  header["map_file"] = absolute(world.map.yaml_path);
  header["map_image"] = absolute(world.map.image_path);
  header["rules"] = setup.rules_path;
  header["task"] = {{"from", setup.from}, {"to", setup.to}};
  header["robot"] = setup.robot_name;
  header["robot_urdf"] = setup.robot_urdf;
  header["wheel_speed_limit_fallback_radps"] = setup.wheel_speed_limit_fallback_radps;
  header["lattice_m"] = setup.lattice_m;
  header["v_max_mps"] = setup.v_max_mps;
  header["obstacle_height_m"] = setup.obstacle_height_m;
  header["wall_height_m"] = setup.wall_height_m;
  return header;
}

TrialTask task_facing_goal(const Vec2& start, const Vec2& goal, double goal_tolerance_m) {
  TrialTask task;
  task.start = start;
  task.goal = goal;
  task.goal_tolerance_m = goal_tolerance_m;
  const Vec2 toward = goal - start;
  task.start_theta_rad = std::atan2(toward.y(), toward.x());
  return task;
}

double TrialLog::timestep_s() const { return header.at("timestep_s").get<double>(); }

TrialTask TrialLog::task() const {
  TrialTask t;
  const auto& s = header.at("start");
  t.start = Vec2(s.at(0).get<double>(), s.at(1).get<double>());
  t.start_theta_rad = s.at(2).get<double>();
  const auto& g = header.at("goal");
  t.goal = Vec2(g.at(0).get<double>(), g.at(1).get<double>());
  t.goal_tolerance_m = header.at("goal_tolerance_m").get<double>();
  return t;
}

std::string TrialLog::participant() const { return header.value("participant", std::string()); }

namespace {

double num(const nlohmann::json& j, const char* key, const std::string& where) {
  const auto it = j.find(key);
  if (it == j.end() || !it->is_number()) {
    throw InputError(where + ": missing or non-numeric \"" + std::string(key) + "\"");
  }
  return it->get<double>();
}

}  // namespace

std::vector<TrialLog> read_trial_log(const std::string& path) {
  reject_non_regular_file(path, "trial log");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("trial log '" + path + "' does not exist or cannot be read");
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line)) lines.push_back(line);

  std::vector<TrialLog> trials;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::string where = path + ":" + std::to_string(i + 1);
    if (lines[i].empty()) continue;
    const auto j = nlohmann::json::parse(lines[i], nullptr, false);
    if (j.is_discarded() || !j.is_object()) {
      // a torn line ends a trial: the file's last line, or the line before a new header
      const bool last = i + 1 == lines.size();
      const bool before_header = !last && lines[i + 1].find("\"type\":\"header\"") != std::string::npos;
      if ((last || before_header) && !trials.empty()) {
        trials.back().torn = true;
        continue;
      }
      throw InputError(where + ": not a JSON object; every line of a trial log is one JSON object (only the last "
                       "line of a trial may be torn by a kill)");
    }
    const std::string type = j.value("type", std::string());
    if (type == "header") {
      if (j.value("format", std::string()) != kFormat) {
        throw InputError(where + ": header of format '" + j.value("format", std::string()) + "', expected '" + kFormat + "'");
      }
      TrialLog t;
      t.header = j;
      t.line = static_cast<int>(i + 1);
      num(j, "timestep_s", where);
      trials.push_back(std::move(t));
      continue;
    }
    if (trials.empty()) throw InputError(where + ": a \"" + type + "\" record before the first header");
    TrialLog& t = trials.back();
    if (t.outcome) throw InputError(where + ": a \"" + type + "\" record after the trial's outcome (a new trial starts with a header)");
    const long step = static_cast<long>(num(j, "step", where));
    if (type == "state") {
      LoggedState s;
      s.step = step;
      s.t_s = num(j, "t_s", where);
      s.x_m = num(j, "x_m", where);
      s.y_m = num(j, "y_m", where);
      s.theta_rad = num(j, "theta_rad", where);
      s.v_mps = num(j, "v_mps", where);
      s.omega_radps = num(j, "omega_radps", where);
      if (!t.states.empty() && s.step < t.states.back().step) {
        throw InputError(where + ": state step " + std::to_string(s.step) + " goes back (previous " +
                         std::to_string(t.states.back().step) + ")");
      }
      t.states.push_back(s);
    } else if (type == "command") {
      LoggedCommand c;
      c.step = step;
      c.t_s = num(j, "t_s", where);
      c.twist.v_mps = num(j, "v_mps", where);
      c.twist.omega_radps = num(j, "omega_radps", where);
      c.cause = j.value("cause", std::string());
      if (!t.commands.empty() && c.step < t.commands.back().step) {
        throw InputError(where + ": command step " + std::to_string(c.step) + " goes back (previous " +
                         std::to_string(t.commands.back().step) + ")");
      }
      t.commands.push_back(c);
    } else if (type == "collision") {
      LoggedCollision c;
      c.step = step;
      c.t_s = num(j, "t_s", where);
      c.x_m = num(j, "x_m", where);
      c.y_m = num(j, "y_m", where);
      c.begin = j.value("event", std::string("begin")) == "begin";
      t.collisions.push_back(c);
    } else if (type == "outcome") {
      t.outcome = j;
    } else {
      throw InputError(where + ": unknown record type '" + type +
                       "'; expected header, command, state, collision or outcome");
    }
  }
  return trials;
}

TrialLog read_trial(const std::string& path, int index) {
  auto trials = read_trial_log(path);
  if (trials.empty()) throw InputError("trial log '" + path + "' holds no trial (no header line)");
  if (index < 0 || index > static_cast<int>(trials.size())) {
    throw InputError("trial log '" + path + "' holds " + std::to_string(trials.size()) + " trial(s); --trial " +
                     std::to_string(index) + " is not among 1.." + std::to_string(trials.size()) + " (0: the last)");
  }
  return std::move(trials[index == 0 ? trials.size() - 1 : static_cast<std::size_t>(index - 1)]);
}

ReplayResult replay_trial(Simulation& sim, const models::DiffDriveRobot& robot, const TrialLog& log) {
  if (log.states.empty()) throw InputError("the trial has no recorded state to replay to");
  const double dt = sim.model().opt.timestep;
  if (std::abs(dt - log.timestep_s()) > 1e-12) {
    throw InputError("the trial was recorded with timestep " + std::to_string(log.timestep_s()) +
                     " s, the scene has " + std::to_string(dt) + " s");
  }
  const TrialTask task = log.task();
  sim.reset(task.start.x(), task.start.y(), task.start_theta_rad);
  TwistLimiter limiter(robot);
  const Probe probe(sim.model());
  ReplayResult r;
  r.steps = log.states.back().step;
  std::size_t next_cmd = 0, next_state = 0;
  Twist requested;
  for (long step = 0;; ++step) {
    // the recorded states' steps
    while (next_state < log.states.size() && log.states[next_state].step == step) {
      const RobotPose p = sim.pose();
      const Measured mv = probe.measure(sim.data(), p.theta_rad);
      LoggedState s;
      s.step = step;
      s.t_s = static_cast<double>(step) * dt;
      s.x_m = p.x_m;
      s.y_m = p.y_m;
      s.theta_rad = p.theta_rad;
      s.v_mps = mv.v_mps;
      s.omega_radps = mv.omega_radps;
      r.states.push_back(s);
      ++next_state;
    }
    if (step >= r.steps) break;
    while (next_cmd < log.commands.size() && log.commands[next_cmd].step <= step) requested = log.commands[next_cmd++].twist;
    double left = 0, right = 0;
    limiter.update(requested, dt, left, right);
    sim.step_open_loop(left, right, 1);
  }
  r.final_pose = sim.pose();
  const LoggedState& rec = log.states.back();
  r.recorded_pose = RobotPose{rec.x_m, rec.y_m, rec.theta_rad};
  r.position_error_m = std::hypot(r.final_pose.x_m - rec.x_m, r.final_pose.y_m - rec.y_m);
  r.heading_error_rad = std::abs(std::remainder(r.final_pose.theta_rad - rec.theta_rad, 2 * M_PI));
  return r;
}

}  // namespace aplnav::sim
