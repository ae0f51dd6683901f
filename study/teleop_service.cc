// Teleoperation trials of the study's participants, each on a thread of its own.
#include "study/teleop_service.h"

#include <stdlib.h>
#include <time.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <stdexcept>

#include "render/planner_drawing.h"
#include "sim/scene_builder.h"
#include "sim/simulation.h"
#include "sim/teleop_remote.h"
#include "worlds/errors.h"

namespace aplnav::study {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

TeleopReply error_reply(int status, const std::string& message) { return {status, {{"error", message}}}; }

void require_positive(double value, const char* name) {
  if (!(value > 0) || !std::isfinite(value)) {
    throw InputError(std::string("teleoperation option ") + name + " must be a positive number, not " +
                     std::to_string(value));
  }
}

}  // namespace

// One trial. What start() sets before the thread runs is read-only afterwards; the rest is guarded.
struct TeleopService::Trial {
  Trial(sim::KeyMapping keys, double idle_timeout_s) : source(keys, idle_timeout_s) {}

  std::string participant, kind, file;
  int number = 0;
  sim::TrialTask task;
  double max_time_s = 0;
  sim::KeyMapping keys;
  nlohmann::ordered_json header;
  std::unique_ptr<sim::Simulation> simulation;
  std::unique_ptr<sim::TrialRecorder> recorder;
  sim::RemoteKeySource source;
  std::thread thread;
  bool done = false;  // guarded by the service's mutex_: the thread has published its outcome

  mutable std::mutex mutex;
  // guarded by mutex
  sim::TrialFrame frame;
  bool colliding = false;
  std::vector<Vec2> trail;
  std::string outcome;
  double time_to_goal_s = -1;
  std::string error;
  TeleopTrialStats stats;
};

TeleopService::TeleopService(TeleopServiceOptions options) : options_(std::move(options)) {
  if (options_.folder.empty()) throw InputError("the teleoperation service needs a folder for its trial logs");
  if (options_.max_concurrent < 1) {
    throw InputError("teleoperation option max_concurrent must be at least 1, not " +
                     std::to_string(options_.max_concurrent));
  }
  require_positive(options_.idle_timeout_s, "idle_timeout_s");
  require_positive(options_.max_time_s, "max_time_s");
  require_positive(options_.goal_tolerance_m, "goal_tolerance_m");
  require_positive(options_.keys.v_mps, "keys.v_mps");
  require_positive(options_.keys.omega_radps, "keys.omega_radps");
  require_positive(options_.max_accel_mps2, "max_accel_mps2");
  require_positive(options_.obstacle_height_m, "obstacle_height_m");
  require_positive(options_.wall_height_m, "wall_height_m");
  require_positive(options_.retry_after_s, "retry_after_s");
  if (!(options_.timestep_s >= 1e-4 && options_.timestep_s <= 0.02)) {
    throw InputError("teleoperation option timestep_s must lie in 0.0001..0.02 s, not " +
                     std::to_string(options_.timestep_s));
  }
  if (!(options_.wheel_speed_limit_fallback_radps >= 0)) {
    throw InputError("teleoperation option wheel_speed_limit_fallback_radps must be >= 0 (0: the URDF's)");
  }
  std::error_code ec;
  fs::create_directories(options_.folder, ec);
  if (!fs::is_directory(options_.folder)) {
    throw InputError("cannot make the teleoperation trial folder '" + options_.folder + "'" +
                     (ec ? ": " + ec.message() : std::string()));
  }
  models::RobotLoadOptions ro;
  ro.fallback_wheel_speed_radps = options_.wheel_speed_limit_fallback_radps;
  ro.max_accel_mps2 = options_.max_accel_mps2;
  robot_urdf_ = options_.robot_urdf.empty() ? models::default_robot_urdf()
                                            : fs::absolute(options_.robot_urdf).lexically_normal().string();
  robot_ = models::load_diffdrive_urdf(robot_urdf_, ro);
}

TeleopService::~TeleopService() { stop(); }

std::shared_ptr<TeleopService::Trial> TeleopService::latest(const std::string& participant) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = trials_.find(participant);
  return it == trials_.end() ? nullptr : it->second;
}

int TeleopService::running() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return running_;
}

TeleopReply TeleopService::start(const TeleopStart& request) {
  static const std::regex kId("[A-Za-z0-9_-]{1,64}");
  if (!std::regex_match(request.participant, kId)) {
    return error_reply(400, "participant id '" + request.participant + "' is not 1 to 64 letters, digits, '_' or '-'");
  }
  if (request.kind != "training" && request.kind != "main") {
    return error_reply(400, "trial kind '" + request.kind + "' is neither \"training\" nor \"main\"");
  }
  if (!request.scenario) return error_reply(500, "a teleoperation trial was started without a world");

  // reserve a place, so that two starts of one participant or beyond the cap cannot race
  std::shared_ptr<Trial> previous;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopping_) return error_reply(503, "the server is shutting down; teleoperation is closed");
    const auto it = trials_.find(request.participant);
    if (starting_.count(request.participant) || (it != trials_.end() && !it->second->done)) {
      return error_reply(409, "a teleoperation trial of yours is running; end it (or let it end) before starting another");
    }
    if (running_ >= options_.max_concurrent) {
      TeleopReply full = error_reply(503, "teleoperation is full (" + std::to_string(options_.max_concurrent) +
                                              " participants are driving); try again in a moment");
      full.body["retry_after_s"] = options_.retry_after_s;
      return full;
    }
    starting_[request.participant] = true;
    ++running_;
    if (it != trials_.end()) previous = it->second;
  }
  const auto release = [&] {
    std::lock_guard<std::mutex> lock(mutex_);
    starting_.erase(request.participant);
    --running_;
    ended_.notify_all();
  };
  // the previous trial has ended; its thread is finishing or finished
  if (previous && previous->thread.joinable()) previous->thread.join();

  auto trial = std::make_shared<Trial>(options_.keys, options_.idle_timeout_s);
  const planner::Scenario& sc = *request.scenario;
  std::string scene_dir;
  try {
    // the task first: nothing is written for a bad start or goal. The robot's footprint must lie in
    // free space at the start (MuJoCo would throw it out of an obstacle).
    trial->task = sim::task_facing_goal(sc.point(request.from, "start", robot_.footprint_radius_m),
                                        sc.point(request.to, "goal"), options_.goal_tolerance_m);
    trial->participant = request.participant;
    trial->kind = request.kind;
    trial->max_time_s = options_.max_time_s;
    trial->keys = options_.keys;

    // the log: the participant's first unused number for this kind
    for (int n = 1;; ++n) {
      const fs::path f = fs::path(options_.folder) / (request.participant + "-" + request.kind + "-" + std::to_string(n) + ".jsonl");
      if (!fs::exists(f)) {
        trial->number = n;
        trial->file = fs::absolute(f).lexically_normal().string();
        break;
      }
    }
    // the rules beside it, so that `aplnav teleop analyze` judges the trial by them
    sim::TrialSetupRecord record;
    record.participant = request.participant;
    if (!sc.rules_yaml().empty()) {
      const std::string rules_file = trial->file.substr(0, trial->file.size() - 6) + ".rules.yaml";
      std::ofstream out(rules_file, std::ios::binary);
      out << sc.rules_yaml();
      out.close();
      if (!out) throw InputError("cannot write the trial's rules to '" + rules_file + "'");
      record.rules_path = rules_file;
    }
    record.from = request.from;
    record.to = request.to;
    record.robot_name = robot_.name;
    record.robot_urdf = robot_urdf_;
    record.wheel_speed_limit_fallback_radps = options_.wheel_speed_limit_fallback_radps;
    record.lattice_m = sc.lattice().spacing_m;
    record.v_max_mps = sc.lattice().v_max_mps;
    record.obstacle_height_m = options_.obstacle_height_m;
    record.wall_height_m = options_.wall_height_m;
    trial->header = sim::trial_header(sc.world(), record);
    trial->header["trial_kind"] = request.kind;
    trial->header["trial_number"] = trial->number;

    // the scene in a folder of its own, removed once MuJoCo has compiled it
    std::string pattern = (fs::temp_directory_path() / "aplnav-teleop-scene-XXXXXX").string();
    if (!::mkdtemp(pattern.data())) throw std::runtime_error("cannot make a folder for the trial's scene under " +
                                                             fs::temp_directory_path().string());
    scene_dir = pattern;
    sim::SceneOptions so;
    so.timestep_s = options_.timestep_s;
    so.obstacle_height_m = options_.obstacle_height_m;
    so.wall_height_m = options_.wall_height_m;
    so.overlays = render::rule_floor_overlays(sc.rules());
    {
      // one scene built and compiled at a time in the process: MuJoCo's XML compiler keeps global
      // state, and a start then takes one core, not both, from the trials that run
      static std::mutex build_mutex;
      std::lock_guard<std::mutex> lock(build_mutex);
      const sim::SceneInfo scene = sim::write_scene(sc.world(), robot_, so, scene_dir);
      trial->simulation = std::make_unique<sim::Simulation>(scene.xml_path, robot_);
    }
    std::error_code ec;
    fs::remove_all(scene_dir, ec);
    scene_dir.clear();
    // written by a thread of its own: the simulation never waits for the disk
    trial->recorder = std::make_unique<sim::TrialRecorder>(trial->file, /*background=*/true);
  } catch (const std::exception& e) {
    if (!scene_dir.empty()) {
      std::error_code ec;
      fs::remove_all(scene_dir, ec);
    }
    release();
    return error_reply(dynamic_cast<const InputError*>(&e) ? 400 : 500, e.what());
  }
  trial->frame.pose = {trial->task.start.x(), trial->task.start.y(), trial->task.start_theta_rad};
  trial->frame.distance_to_goal_m = (trial->task.start - trial->task.goal).norm();
  trial->stats.participant = trial->participant;
  trial->stats.trial = trial->number;

  nlohmann::json body;
  body["trial"] = trial->number;
  body["kind"] = trial->kind;
  body["file"] = trial->file;
  body["start"] = {trial->task.start.x(), trial->task.start.y(), trial->task.start_theta_rad};
  body["goal"] = {trial->task.goal.x(), trial->task.goal.y()};
  body["goal_tolerance_m"] = trial->task.goal_tolerance_m;
  body["max_time_s"] = trial->max_time_s;
  body["keys"] = {{"v_mps", trial->keys.v_mps}, {"omega_radps", trial->keys.omega_radps}};
  {
    std::lock_guard<std::mutex> lock(mutex_);
    starting_.erase(request.participant);
    trials_[request.participant] = trial;
    trial->source.touch();  // the idle time counts from here, not from before the scene was built
    trial->thread = std::thread([this, trial] { run(trial); });
    ended_.notify_all();  // a stop() waits for starts in progress
  }
  return {201, body};
}

void TeleopService::run(const std::shared_ptr<Trial>& trial) {
  sim::TrialOptions to;
  to.max_time_s = trial->max_time_s;
  to.end_at_goal = true;
  to.end_at_collision = options_.end_on_collision;
  to.keys = trial->keys;
  const double dt = trial->simulation->model().opt.timestep;
  const long state_every = std::max(1L, std::lround(to.state_period_s / dt));
  Clock::time_point wall0;
  double cpu0 = 0;
  const auto observer = [&](const sim::TrialFrame& frame) {
    const auto now = Clock::now();
    const double cpu = thread_cpu_s();
    if (frame.step == 0) {
      wall0 = now;
      cpu0 = cpu;
    }
    const double wall = std::chrono::duration<double>(now - wall0).count();
    const bool colliding = trial->simulation->in_collision();
    const auto applied = trial->source.take_applied();
    {
      std::lock_guard<std::mutex> lock(trial->mutex);
      trial->frame = frame;
      trial->colliding = colliding;
      if (frame.step % state_every == 0) trial->trail.push_back(Vec2(frame.pose.x_m, frame.pose.y_m));
      TeleopTrialStats& s = trial->stats;
      s.simulated_s = frame.t_s;
      s.wall_s = wall;
      s.cpu_s = cpu - cpu0;
      if (wall - frame.t_s > s.max_lag_s) {
        s.max_lag_s = wall - frame.t_s;
        s.max_lag_t_s = frame.t_s;
      }
      if (frame.behind_real_time) ++s.steps_behind;
    }
    // every event taken here took effect at an earlier step (the source is polled after the
    // observer), so this frame is the first published pose it moved
    if (!applied.empty()) {
      const auto published = Clock::now();
      std::lock_guard<std::mutex> lock(trial->mutex);
      for (const auto& a : applied) {
        trial->stats.latencies_s.push_back(std::chrono::duration<double>(published - a.submitted).count());
      }
    }
    return true;
  };
  std::string outcome, error;
  double time_to_goal = -1;
  sim::TrialResult result;
  try {
    result = sim::run_trial(*trial->simulation, robot_, trial->source, trial->task, to, trial->header,
                            trial->recorder.get(), observer);
    outcome = result.outcome;
    time_to_goal = result.time_to_goal_s;
    trial->recorder->close();
  } catch (const std::exception& e) {
    outcome = "failed";
    error = e.what();
  }
  trial->source.finished();
  trial->recorder.reset();
  {
    std::lock_guard<std::mutex> lock(trial->mutex);
    trial->outcome = outcome;
    trial->error = error;
    trial->time_to_goal_s = time_to_goal;
    trial->stats.outcome = outcome;
    if (outcome != "failed") {
      trial->frame.step = result.steps;
      trial->frame.t_s = result.time_s;
      trial->frame.pose = result.final_pose;
      trial->frame.distance_to_goal_m = result.distance_to_goal_m;
      trial->frame.driven_m = result.driven_m;
      trial->frame.collisions = result.collisions;
      const Vec2 last(result.final_pose.x_m, result.final_pose.y_m);
      if (trial->trail.empty() || trial->trail.back() != last) trial->trail.push_back(last);
    }
  }
  trial->simulation.reset();
  std::lock_guard<std::mutex> lock(mutex_);
  trial->done = true;
  --running_;
  ended_.notify_all();
}

TeleopReply TeleopService::key(const std::string& participant, const nlohmann::json& event) {
  // the event's form first: a malformed one is refused whatever the trial's state
  if (!event.is_object()) return error_reply(400, "a key event is a JSON object {\"trial\", \"key\", \"action\"}");
  for (auto it = event.begin(); it != event.end(); ++it) {
    if (it.key() != "trial" && it.key() != "key" && it.key() != "action") {
      return error_reply(400, "unknown field \"" + it.key() + "\" in the key event; its fields are trial, key and action");
    }
  }
  const auto trial_it = event.find("trial");
  if (trial_it == event.end() || !trial_it->is_number_integer()) {
    return error_reply(400, "the key event's \"trial\" must be the trial's number (an integer)");
  }
  const auto key_it = event.find("key");
  if (key_it == event.end() || !key_it->is_string()) {
    return error_reply(400, "the key event's \"key\" must be a key name (a string)");
  }
  const auto key = sim::parse_remote_key(key_it->get<std::string>());
  if (!key) {
    return error_reply(400, "unknown key '" + key_it->get<std::string>() +
                                "'; keys: up down left right (or ArrowUp ... ArrowRight, w a s d), space, end");
  }
  const auto action_it = event.find("action");
  if (action_it == event.end() || !action_it->is_string() ||
      (*action_it != "press" && *action_it != "release")) {
    return error_reply(400, "the key event's \"action\" must be \"press\" or \"release\"");
  }
  const auto trial = latest(participant);
  if (!trial) return error_reply(404, "no teleoperation trial has been started");
  const long number = trial_it->get<long>();
  if (number != trial->number) {
    return error_reply(409, "trial " + std::to_string(number) + " is not your current trial (" +
                                std::to_string(trial->number) + ")");
  }
  const long sequence = trial->source.submit(*key, *action_it == "press");
  if (sequence == 0) {
    std::lock_guard<std::mutex> lock(trial->mutex);
    return error_reply(409, "the trial has ended" + (trial->outcome.empty() ? std::string() : " (" + trial->outcome + ")") +
                                "; start a new one to drive again");
  }
  return {200, {{"accepted", true}, {"sequence", sequence}}};
}

TeleopReply TeleopService::end(const std::string& participant) {
  const auto trial = latest(participant);
  if (!trial) return error_reply(404, "no teleoperation trial has been started");
  if (trial->source.submit(sim::TeleopKey::kEnd, true) == 0) {
    std::lock_guard<std::mutex> lock(trial->mutex);
    return error_reply(409, "the trial has ended" + (trial->outcome.empty() ? std::string() : " (" + trial->outcome + ")"));
  }
  return state(participant);
}

TeleopReply TeleopService::state(const std::string& participant, long since) {
  const auto trial = latest(participant);
  if (!trial) return error_reply(404, "no teleoperation trial has been started");
  trial->source.touch();
  nlohmann::json j;
  j["trial"] = trial->number;
  j["kind"] = trial->kind;
  j["file"] = trial->file;
  std::lock_guard<std::mutex> lock(trial->mutex);
  const sim::TrialFrame& f = trial->frame;
  j["running"] = trial->outcome.empty();
  j["step"] = f.step;
  j["t_s"] = f.t_s;
  j["pose"] = {f.pose.x_m, f.pose.y_m, f.pose.theta_rad};
  j["distance_to_goal_m"] = f.distance_to_goal_m;
  j["driven_m"] = f.driven_m;
  j["collisions"] = f.collisions;
  j["colliding"] = trial->colliding;
  j["start"] = {trial->task.start.x(), trial->task.start.y(), trial->task.start_theta_rad};
  j["goal"] = {trial->task.goal.x(), trial->task.goal.y()};
  j["goal_tolerance_m"] = trial->task.goal_tolerance_m;
  j["max_time_s"] = trial->max_time_s;
  const long length = static_cast<long>(trial->trail.size());
  const long from = std::clamp(since, 0L, length);
  nlohmann::json trail = nlohmann::json::array();
  for (long i = from; i < length; ++i) trail.push_back({trial->trail[i].x(), trial->trail[i].y()});
  j["trail_from"] = from;
  j["trail"] = std::move(trail);
  j["trail_length"] = length;
  j["outcome"] = trial->outcome.empty() ? nlohmann::json(nullptr) : nlohmann::json(trial->outcome);
  j["time_to_goal_s"] = trial->time_to_goal_s >= 0 ? nlohmann::json(trial->time_to_goal_s) : nlohmann::json(nullptr);
  j["error"] = trial->error.empty() ? nlohmann::json(nullptr) : nlohmann::json(trial->error);
  return {200, j};
}

bool TeleopService::wait_until_ended(const std::string& participant, std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mutex_);
  return ended_.wait_for(lock, timeout, [&] {
    const auto it = trials_.find(participant);
    return it != trials_.end() && it->second->done;
  });
}

std::optional<TeleopTrialStats> TeleopService::stats(const std::string& participant) const {
  const auto trial = latest(participant);
  if (!trial) return std::nullopt;
  std::lock_guard<std::mutex> lock(trial->mutex);
  return trial->stats;
}

void TeleopService::stop() {
  std::vector<std::shared_ptr<Trial>> all;
  {
    std::unique_lock<std::mutex> lock(mutex_);
    stopping_ = true;
    // a start() that is building its trial finishes first (it then runs and is stopped below)
    ended_.wait(lock, [&] { return starting_.empty(); });
    for (const auto& [id, trial] : trials_) all.push_back(trial);
  }
  for (const auto& trial : all) trial->source.request_end("stopped");
  for (const auto& trial : all) {
    if (trial->thread.joinable()) trial->thread.join();
  }
}

TrialCompliance trial_compliance(const sim::TrialLog& log, const planner::Scenario& scenario,
                                 const planner::Weights& weights) {
  if (log.states.empty()) throw InputError("the trial recorded no state (pose), so it has no path to judge");
  const sim::TrialTask task = log.task();
  const double v_max = scenario.lattice().v_max_mps;
  std::vector<sim::TimedPoint> driven;
  driven.reserve(log.states.size());
  for (const auto& s : log.states) driven.push_back({s.t_s, Vec2(s.x_m, s.y_m)});
  TrialCompliance c;
  c.driven = sim::analyze_trajectory(driven, scenario.rules(), v_max, task.goal, task.goal_tolerance_m);
  const planner::Scenario::Route route = scenario.route(weights, task.start, task.goal);
  c.planned = sim::analyze_trajectory(sim::timed_polyline(route.points, route.speed_mps), scenario.rules(), v_max,
                                      task.goal, 1e-6);
  return c;
}

nlohmann::ordered_json compliance_json(const TrialCompliance& compliance) {
  nlohmann::ordered_json j;
  j["driven"] = sim::figures_json(compliance.driven);
  j["planned"] = sim::figures_json(compliance.planned);
  return j;
}

}  // namespace aplnav::study
