// `aplnav teleop` (drive a task by keyboard or script, recording the trial), `aplnav teleop replay`
// (re-simulate a recorded trial from its command stream) and `aplnav teleop analyze` (rule compliance
// of the driven path beside the planner's paths for the same task).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "app/flags.h"
#include "app/teleop_window.h"
#include "models/robot_model.h"
#include "planner/scenario.h"
#include "planner/search.h"
#include "sim/scene_builder.h"
#include "sim/simulation.h"
#include "sim/teleop_analysis.h"
#include "sim/teleop_source.h"
#include "sim/teleop_trial.h"
#include "worlds/errors.h"
#include "worlds/input_file.h"
#include "worlds/world.h"

namespace aplnav::app {
namespace {

namespace fs = std::filesystem;
using namespace aplnav::planner;

// What a trial's world is built from; recorded in the header so that replay and analysis rebuild it.
struct WorldFlags {
  ScenarioFlags scenario;
  RobotFlags robot;
  SceneFlags scene;
  WorldFlags() {
    scenario.radius_m = 0;   // the robot's footprint radius + 2 cm
    scenario.v_max_mps = 0;  // min(1.0, 80% of the robot's top speed)
  }
};

struct Setup {
  models::DiffDriveRobot robot;
  std::string robot_urdf;
  std::optional<Scenario> scenario;
  std::string rules_path;  // absolute, or "none"
  double v_max_mps = 0;
  std::unique_ptr<SceneDir> scene_dir;
  sim::SceneInfo scene;
};

std::string absolute(const std::string& p) { return p.empty() ? p : fs::absolute(p).lexically_normal().string(); }

std::unique_ptr<Setup> load_setup(const WorldFlags& f, const CLI::App& cmd, bool with_scene) {
  auto s = std::make_unique<Setup>();
  s->robot = load_robot(f.robot, &s->robot_urdf);
  // the planner's graph, as aplnav sim builds it for this robot
  s->scenario = load_scenario(f.scenario, cmd, nullptr, s->robot.footprint_radius_m, s->robot.max_speed_mps());
  s->rules_path = s->scenario->rules_path().empty() ? std::string("none") : absolute(s->scenario->rules_path());
  s->v_max_mps = s->scenario->lattice().v_max_mps;

  // the scene in a temporary folder
  if (with_scene) {
    const sim::SceneOptions so = scene_options(f.scene, s->scenario->rules());
    s->scene_dir = std::make_unique<SceneDir>("", "aplnav-teleop");
    s->scene = sim::write_scene(s->scenario->world(), s->robot, so, s->scene_dir->path());
  }
  return s;
}

// The setup of a recorded trial. An error in what its header names (a world moved away, a robot
// deleted) says which log and trial it came from; a trial without a recorded state has nothing to replay
// or analyse.
WorldFlags flags_from_header(const nlohmann::json& h);

std::unique_ptr<Setup> load_trial_setup(const sim::TrialLog& log, const std::string& path, const std::string& rules,
                                        const CLI::App& cmd, bool with_scene) {
  const std::string at = path + ":" + std::to_string(log.line);
  if (log.states.empty()) {
    throw InputError(at + ": the trial recorded no state (pose), so there is nothing to replay or analyse");
  }
  try {
    WorldFlags f = flags_from_header(log.header);
    if (!rules.empty()) f.scenario.rules = rules;
    return load_setup(f, cmd, with_scene);
  } catch (const InputError& e) {
    throw InputError("rebuilding the trial of " + at + ": " + e.what());
  } catch (const nlohmann::json::exception& e) {
    throw InputError(at + ": the trial's header holds a field of the wrong type: " + e.what());
  }
}

// The header fields that rebuild the trial's setup. The world is the exact file the trial loaded
// ("world_file": world.yaml or a bare map's YAML of any name); logs written before it was recorded name
// only the world's folder ("world_dir"), which loads when it holds world.yaml or map.yaml.
WorldFlags flags_from_header(const nlohmann::json& h) {
  WorldFlags f;
  f.scenario.world = h.value("world_file", std::string());
  if (f.scenario.world.empty()) f.scenario.world = h.value("world_dir", std::string());
  f.scenario.rules = h.value("rules", std::string());
  f.robot.robot = h.value("robot_urdf", std::string());
  f.robot.wheel_speed_limit = h.value("wheel_speed_limit_fallback_radps", 0.0);
  f.robot.max_accel = h.value("max_accel_mps2", 1.0);
  f.scenario.lattice_m = h.value("lattice_m", 1.0);
  f.scenario.v_max_mps = h.value("v_max_mps", 0.0);
  f.scene.timestep_s = h.value("timestep_s", 0.005);
  f.scene.obstacle_height_m = h.value("obstacle_height_m", 1.2);
  f.scene.wall_height_m = h.value("wall_height_m", 2.5);
  return f;
}

void add_world_flags(CLI::App* cmd, WorldFlags& f) {
  ScenarioFlagSet set;
  set.robot = true;
  set.shape = false;
  set.session = false;
  add_scenario_flags(cmd, f.scenario, set);
  add_robot_flags(cmd, f.robot, /*with_packages=*/false);
  add_scene_flags(cmd, f.scene);
}

struct TeleopFlags {
  WorldFlags world;
  std::string from, to, participant, record, script;
  bool keyboard = false;
  bool real_time = false;
  double key_v_mps = 0.5;
  double key_omega_radps = 1.0;
  double goal_tolerance_m = 0.3;
  double max_time_s = 1800;
  bool json = false;
};

int run_teleop(const TeleopFlags& f, const CLI::App& cmd) {
  sim::MujocoMessageGuard guard;
  // check every input before anything is recorded
  if (f.keyboard == !f.script.empty()) throw InputError("teleop needs exactly one of --keyboard and --script FILE");
  if (f.from.empty() || f.to.empty()) throw InputError("teleop needs --from A and --to B (area ids or x,y)");
  if (f.participant.empty()) throw InputError("teleop needs --participant ID");
  if (!(f.goal_tolerance_m > 0) || !(f.max_time_s > 0) || !(f.key_v_mps > 0) || !(f.key_omega_radps > 0)) {
    throw InputError("--goal-tolerance, --max-time, --key-speed and --key-turn-rate must be positive");
  }
  std::optional<sim::CommandScript> script;
  if (!f.script.empty()) script = sim::load_command_script(f.script);
  // trials are appended: only to a file that already reads as a trial log
  if (!f.record.empty()) require_output_file(f.record, "--record");
  if (!f.record.empty() && fs::exists(f.record) && fs::file_size(f.record) > 0) {
    try {
      sim::read_trial_log(f.record);
    } catch (const InputError& e) {
      throw InputError("--record " + f.record + " exists and is not a trial log (" + e.what() +
                       "); trials are appended to a log, so choose another file");
    }
  }
  const auto s = load_setup(f.world, cmd, true);
  const Scenario& sc = *s->scenario;
  // the robot is placed at the start: its footprint must lie in free space (MuJoCo would throw it out of
  // an obstacle); the goal is a point to reach
  const sim::TrialTask task = sim::task_facing_goal(sc.point(f.from, "--from", s->robot.footprint_radius_m),
                                                    sc.point(f.to, "--to"), f.goal_tolerance_m);
  if (s->v_max_mps > s->robot.max_speed_mps()) {
    throw InputError("--v-max exceeds the robot's top speed of " + std::to_string(s->robot.max_speed_mps()) + " m/s");
  }

  // the header: everything replay and analysis need to rebuild the trial
  sim::TrialSetupRecord record;
  record.participant = f.participant;
  record.rules_path = s->rules_path;
  record.from = f.from;
  record.to = f.to;
  record.robot_name = s->robot.name;
  record.robot_urdf = s->robot_urdf;
  record.wheel_speed_limit_fallback_radps = f.world.robot.wheel_speed_limit;
  record.lattice_m = f.world.scenario.lattice_m;
  record.v_max_mps = s->v_max_mps;
  record.obstacle_height_m = f.world.scene.obstacle_height_m;
  record.wall_height_m = f.world.scene.wall_height_m;
  nlohmann::ordered_json header = sim::trial_header(sc.world(), record);
  if (script) header["script"] = absolute(f.script);

  sim::Simulation simulation(s->scene.xml_path, s->robot);
  sim::TrialOptions to;
  to.keys.v_mps = f.key_v_mps;
  to.keys.omega_radps = f.key_omega_radps;
  to.max_time_s = f.max_time_s;
  std::unique_ptr<sim::TrialRecorder> recorder;
  if (!f.record.empty()) recorder = std::make_unique<sim::TrialRecorder>(f.record);

  // drive: a script as fast as possible (or paced), or the keyboard through the window
  sim::TrialResult r;
  if (script) {
    sim::ScriptSource source(*script, to.keys, f.real_time);
    r = sim::run_trial(simulation, s->robot, source, task, to, header, recorder.get());
  } else {
    sim::KeySource keys(to.keys);
    TeleopWindow window(simulation.model(), simulation.data(), keys, task.goal, task.goal_tolerance_m,
                        "aplnav teleop: " + f.participant + ", " + f.from + " -> " + f.to);
    r = sim::run_trial(simulation, s->robot, keys, task, to, header, recorder.get(),
                       [&](const sim::TrialFrame& frame) { return window.update(frame); });
  }

  if (f.json) {
    nlohmann::ordered_json j;
    j["participant"] = f.participant;
    j["outcome"] = r.outcome;
    j["steps"] = r.steps;
    j["time_s"] = r.time_s;
    j["time_to_goal_s"] = r.time_to_goal_s >= 0 ? nlohmann::ordered_json(r.time_to_goal_s) : nullptr;
    j["final"] = {r.final_pose.x_m, r.final_pose.y_m, r.final_pose.theta_rad};
    j["distance_to_goal_m"] = r.distance_to_goal_m;
    j["driven_m"] = r.driven_m;
    j["collisions"] = r.collisions;
    j["commands"] = r.commands;
    j["states"] = r.states;
    j["record"] = f.record;
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("teleop %s -> %s on %s, participant %s (%s)\n", f.from.c_str(), f.to.c_str(), sc.world().name.c_str(),
                f.participant.c_str(), script ? ("script " + f.script).c_str() : "keyboard");
    std::printf("  outcome %s after %.2f s (%ld steps), %.2f m from the goal\n", r.outcome.c_str(), r.time_s, r.steps,
                r.distance_to_goal_m);
    std::printf("  driven %.2f m, %d collisions (%.2f s in contact), %d commands, %d states\n", r.driven_m,
                r.collisions, r.collision_time_s, r.commands, r.states);
    if (!f.record.empty()) std::printf("  recorded to %s\n", f.record.c_str());
  }
  for (const auto& w : guard.warnings()) std::fprintf(stderr, "aplnav: MuJoCo warning: %s\n", w.c_str());
  return 0;
}

struct ReplayFlags {
  std::string log;
  int trial = 0;
  bool json = false;
};

int run_replay(const ReplayFlags& f, const CLI::App& cmd) {
  sim::MujocoMessageGuard guard;
  const sim::TrialLog log = sim::read_trial(f.log, f.trial);
  const auto s = load_trial_setup(log, f.log, "", cmd, true);
  sim::Simulation simulation(s->scene.xml_path, s->robot);
  const sim::ReplayResult r = sim::replay_trial(simulation, s->robot, log);
  const bool ok = r.position_error_m <= 0.01;
  if (f.json) {
    nlohmann::ordered_json j;
    j["log"] = f.log;
    j["participant"] = log.participant();
    j["complete"] = log.outcome.has_value();
    j["torn"] = log.torn;
    j["steps"] = r.steps;
    j["commands"] = log.commands.size();
    j["recorded"] = {r.recorded_pose.x_m, r.recorded_pose.y_m, r.recorded_pose.theta_rad};
    j["replayed"] = {r.final_pose.x_m, r.final_pose.y_m, r.final_pose.theta_rad};
    j["position_error_m"] = r.position_error_m;
    j["heading_error_rad"] = r.heading_error_rad;
    j["within_1cm"] = ok;
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("replay of %s (participant %s, %s%s): %zu commands, %ld steps\n", f.log.c_str(),
                log.participant().c_str(), log.outcome ? "complete" : "no outcome: the process died",
                log.torn ? ", torn last line dropped" : "", log.commands.size(), r.steps);
    std::printf("  recorded final pose (%.4f, %.4f, %.4f)\n", r.recorded_pose.x_m, r.recorded_pose.y_m,
                r.recorded_pose.theta_rad);
    std::printf("  replayed final pose (%.4f, %.4f, %.4f)\n", r.final_pose.x_m, r.final_pose.y_m, r.final_pose.theta_rad);
    std::printf("  error %.6f m, %.6f rad: %s\n", r.position_error_m, r.heading_error_rad,
                ok ? "within 1 cm" : "MORE than 1 cm");
  }
  return ok ? 0 : 1;
}

struct AnalyzeFlags {
  std::string log;
  std::string rules;
  std::string weights;  // a weights file (e.g. a final specification)
  std::string session;  // a finished learning session
  int trial = 0;
  bool json = false;
};

// Figures of the planner's optimal path for the task under weights w, from the trial's start through
// the lattice path to its goal, timed by the edges' speeds.
sim::TrajectoryFigures planned_figures(const Scenario& scenario, const Weights& w, const sim::TrialTask& task,
                                       const RuleSet& zones, double v_max_mps) {
  const Scenario::Route route = scenario.route(w, task.start, task.goal);
  return sim::analyze_trajectory(sim::timed_polyline(route.points, route.speed_mps), zones, v_max_mps, task.goal, 1e-6);
}

int run_analyze(const AnalyzeFlags& f, const CLI::App& cmd) {
  const sim::TrialLog log = sim::read_trial(f.log, f.trial);
  const auto s = load_trial_setup(log, f.log, f.rules, cmd, false);
  const Scenario& sc = *s->scenario;
  const RuleSet& zones = sc.rules();
  const sim::TrialTask task = log.task();

  // the driven trajectory
  std::vector<sim::TimedPoint> driven;
  for (const auto& st : log.states) driven.push_back({st.t_s, Vec2(st.x_m, st.y_m)});
  struct Column {
    std::string name;
    sim::TrajectoryFigures figures;
  };
  std::vector<Column> columns;
  columns.push_back({"driven", sim::analyze_trajectory(driven, zones, s->v_max_mps, task.goal, task.goal_tolerance_m)});

  // the planner's paths for the same task under each specification
  std::vector<std::pair<std::string, std::string>> specs = {{"initial", "initial"}, {"base", "base"}};
  if (!f.weights.empty()) specs.emplace_back("weights", f.weights);
  for (const auto& [name, spec] : specs) {
    columns.push_back({name, planned_figures(sc, sc.weights(spec), task, zones, s->v_max_mps)});
  }

  // the final specification: planned on the session's own rules and lattice, so that w_final means
  // what it meant there, and judged by the same zones as the driven path
  nlohmann::ordered_json final_info = nullptr;
  if (!f.session.empty()) {
    const SessionInput session = load_session(f.session);
    const std::string& learned_on = session.scenario.world().source_file();
    if (fs::weakly_canonical(learned_on) != fs::weakly_canonical(sc.world().source_file())) {
      throw InputError("--session " + f.session + ": that session was learned on world " + learned_on +
                       ", the trial was driven on " + sc.world().source_file());
    }
    columns.push_back({"final", planned_figures(session.scenario, session.final_weights(), task, zones, s->v_max_mps)});
    const nlohmann::json* fin = session.log.final_record();
    final_info = {{"log", f.session}, {"iterations", fin->value("iterations", 0)},
                  {"converged", fin->value("converged", false)}};
  }

  if (f.json) {
    nlohmann::ordered_json j;
    j["log"] = f.log;
    j["participant"] = log.participant();
    j["world"] = log.header.value("world", std::string());
    j["rules"] = s->rules_path;
    j["task"] = log.header.value("task", nlohmann::json::object());
    j["complete"] = log.outcome.has_value();
    j["outcome"] = log.outcome ? log.outcome->value("outcome", std::string()) : std::string("none (the process died)");
    j["collisions"] = log.outcome ? log.outcome->value("collisions", 0) : 0;
    j["v_max_mps"] = s->v_max_mps;
    for (const auto& c : columns) j[c.name] = sim::figures_json(c.figures);
    if (f.session.empty()) j["final"] = nullptr;
    j["final_session"] = final_info;
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }

  // a table: one row per figure, one column per path
  std::printf("analysis of %s: participant %s, %s %s -> %s, rules %s\n", f.log.c_str(), log.participant().c_str(),
              log.header.value("world", std::string()).c_str(),
              log.header["task"].value("from", std::string()).c_str(), log.header["task"].value("to", std::string()).c_str(),
              s->rules_path.c_str());
  std::printf("  outcome %s\n", log.outcome ? log.outcome->value("outcome", std::string()).c_str() : "none (the process died)");
  std::printf("  %-44s", "figure");
  for (const auto& c : columns) std::printf(" %10s", c.name.c_str());
  std::printf("\n");
  auto row = [&](const std::string& label, auto value) {
    std::printf("  %-44s", label.c_str());
    for (const auto& c : columns) std::printf(" %10.2f", value(c.figures));
    std::printf("\n");
  };
  row("time to goal [s] (-1: not reached)", [](const sim::TrajectoryFigures& t) { return t.time_to_goal_s; });
  row("path length [m]", [](const sim::TrajectoryFigures& t) { return t.path_length_m; });
  for (std::size_t k = 0; k < zones.rules.size(); ++k) {
    const Rule& z = zones.rules[k];
    switch (z.type) {
      case RuleType::kAvoid:
        row(z.id + ": time inside [s]", [k](const sim::TrajectoryFigures& t) { return t.zones[k].time_inside_s; });
        break;
      case RuleType::kSpeedLimit:
        row(z.id + ": time over limit [s]", [k](const sim::TrajectoryFigures& t) { return t.zones[k].time_over_limit_s; });
        row(z.id + ": distance over limit [m]",
            [k](const sim::TrajectoryFigures& t) { return t.zones[k].distance_over_limit_m; });
        break;
      case RuleType::kOneWayRoad:
      case RuleType::kTwoWayRoad:
        row(z.id + ": distance against [m]", [k](const sim::TrajectoryFigures& t) { return t.zones[k].distance_against_m; });
        row(z.id + ": distance along (road use) [m]",
            [k](const sim::TrajectoryFigures& t) { return t.zones[k].distance_along_m; });
        break;
    }
  }
  if (f.session.empty()) std::printf("  (pass --session SESSION_LOG for the final specification's path)\n");
  return 0;
}

}  // namespace

void add_teleop_commands(CLI::App& app, Action& action) {
  auto tf = std::make_shared<TeleopFlags>();
  CLI::App* t = app.add_subcommand("teleop", "Drive a task yourself (keyboard window) or by script, recording the trial");
  add_world_flags(t, tf->world);
  t->add_option("--from", tf->from, "Start: an area id or x,y [m]");
  t->add_option("--to", tf->to, "Goal: an area id or x,y [m]");
  t->add_flag("--keyboard", tf->keyboard, "Drive in a window: arrows or WASD, space stops, Esc ends");
  t->add_option("--script", tf->script,
                "Drive by a command script: lines `<t_s> twist <v> <omega>`, `<t_s> press|release <key>`, `<t_s> end`");
  t->add_flag("--real-time", tf->real_time, "Step a script in real time (keyboard trials always are)");
  t->add_option("--participant", tf->participant, "Participant id, recorded in the log");
  t->add_option("--record", tf->record, "Append the trial to this JSON Lines log");
  t->add_option("--key-speed", tf->key_v_mps, "Speed while forward/backward is held [m/s]")->capture_default_str();
  t->add_option("--key-turn-rate", tf->key_omega_radps, "Turn rate while left/right is held [rad/s]")
      ->capture_default_str();
  t->add_option("--goal-tolerance", tf->goal_tolerance_m, "The goal is reached this close [m]")->capture_default_str();
  t->add_option("--max-time", tf->max_time_s, "End the trial after this long [s]")->capture_default_str();
  t->add_flag("--json", tf->json, "Print JSON instead of text");

  auto rf = std::make_shared<ReplayFlags>();
  CLI::App* r = t->add_subcommand("replay", "Re-simulate a recorded trial from its commands; exit 0 if within 1 cm");
  r->add_option("log", rf->log, "Trial log (JSON Lines)")->required();
  r->add_option("--trial", rf->trial, "Which trial of the log, 1-based (default: the last)");
  r->add_flag("--json", rf->json, "Print JSON instead of text");
  r->callback([rf, r, &action] { action = [rf, r] { return run_replay(*rf, *r); }; });

  auto af = std::make_shared<AnalyzeFlags>();
  CLI::App* a = t->add_subcommand("analyze", "Rule compliance of a trial beside the planner's paths for its task");
  a->add_option("log", af->log, "Trial log (JSON Lines)")->required();
  a->add_option("--rules", af->rules, "Judge against these rules instead of the trial's");
  a->add_option("--weights", af->weights, "Also plan with these weights (a JSON weights file, e.g. a final specification)");
  a->add_option("--session,--final", af->session,
                "A finished learning session's log (aplnav learn; alias --final): also plan with its final "
                "specification");
  a->add_option("--trial", af->trial, "Which trial of the log, 1-based (default: the last)");
  a->add_flag("--json", af->json, "Print JSON instead of text");
  a->callback([af, a, &action] { action = [af, a] { return run_analyze(*af, *a); }; });

  t->callback([tf, t, &action] {
    if (t->get_subcommands().empty()) action = [tf, t] { return run_teleop(*tf, *t); };
  });
}

}  // namespace aplnav::app
