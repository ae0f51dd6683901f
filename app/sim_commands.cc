// `aplnav sim run`, `aplnav sim batch` and `aplnav sim scene`: planned paths executed by the robot in
// MuJoCo. The planner gives the path (as `aplnav plan` does), sim/ builds the scene and drives it.
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "render/planner_drawing.h"
#include "learning/final_spec.h"
#include "models/robot_model.h"
#include "planner/constraints.h"
#include "planner/lattice_graph.h"
#include "planner/rules.h"
#include "planner/search.h"
#include "sim/scene_builder.h"
#include "sim/simulation.h"
#include "worlds/input_error.h"
#include "worlds/world.h"

namespace aplnav::app {
namespace {

namespace fs = std::filesystem;
using namespace aplnav::planner;

// Flags shared by the sim commands.
struct SimFlags {
  std::string world;
  std::string rules;
  std::string weights = "initial";
  std::string robot;                     // URDF; default: models/diffdrive
  std::vector<std::string> packages;     // NAME=DIR
  std::vector<std::string> package_path; // roots
  double wheel_speed_limit = 0;          // fallback [rad/s]
  double max_accel = 1.0;                // [m/s^2]
  double lattice_m = 1.0;
  double v_max_mps = 0;                  // 0: min(1.0, 80% of the robot's top speed)
  double radius_m = 0;                   // 0: the robot's footprint radius + 2 cm
  std::string scene_dir;
  double timestep_s = 0.005;
  double obstacle_height_m = 1.2;
  double wall_height_m = 2.5;
  bool stop_on_collision = false;
  bool json = false;
};

void add_sim_flags(CLI::App* cmd, SimFlags& f, bool with_task_flags) {
  cmd->add_option("--world", f.world, "World folder or world.yaml (default: the embedded facility)");
  cmd->add_option("--rules", f.rules,
                  "rules.yaml of traffic rules (default: <world>/rules.yaml, else <world>/rules/typical.yaml)");
  cmd->add_option("--weights", f.weights,
                  "initial (penalties at u, rewards at l), base (w = 0), a JSON weights file, or final:LOG")
      ->capture_default_str();
  cmd->add_option("--robot", f.robot, "Robot URDF (default: models/diffdrive/urdf/diffdrive.urdf)");
  cmd->add_option("--package", f.packages, "Register a package for package:// URIs: NAME=DIR (repeatable)");
  cmd->add_option("--package-path", f.package_path, "Add a folder to the package search path (repeatable)");
  cmd->add_option("--wheel-speed-limit", f.wheel_speed_limit,
                  "Wheel speed limit [rad/s] for URDFs whose wheel joints give no <limit velocity>");
  cmd->add_option("--max-accel", f.max_accel, "Linear acceleration limit [m/s^2]")->capture_default_str();
  cmd->add_option("--lattice", f.lattice_m, "Planner lattice spacing [m]")->capture_default_str();
  cmd->add_option("--v-max", f.v_max_mps, "Planned full speed [m/s] (default: min(1.0, 80% of the robot's top speed))");
  cmd->add_option("--radius", f.radius_m, "Planner clearance [m] (default: the robot's footprint radius + 0.02)");
  cmd->add_option("--scene-dir", f.scene_dir, "Keep the generated MJCF scene (scene.xml, meshes/) in this folder");
  cmd->add_option("--timestep", f.timestep_s, "MuJoCo timestep [s]")->capture_default_str();
  cmd->add_option("--obstacle-height", f.obstacle_height_m, "Height of obstacles [m]")->capture_default_str();
  cmd->add_option("--wall-height", f.wall_height_m, "Height of the outer walls (obstacles on the map's border) [m]")
      ->capture_default_str();
  if (with_task_flags) cmd->add_flag("--stop-on-collision", f.stop_on_collision, "End a run at its first collision");
  cmd->add_flag("--json", f.json, "Print JSON instead of text");
}

// Everything a run needs: world, robot, planner graph, constraints, weights and the scene.
struct Setup {
  World world;
  models::DiffDriveRobot robot;
  std::string rules_path;
  RuleSet rules;
  LatticeGraph graph;
  ConstraintSet constraints;
  std::vector<double> w;
  sim::SceneInfo scene;
  std::string scene_dir;
  bool remove_scene = false;

  ~Setup() {
    std::error_code ec;
    if (remove_scene) fs::remove_all(scene_dir, ec);
  }
};

std::unique_ptr<Setup> load_setup(const SimFlags& f) {
  auto s = std::make_unique<Setup>();
  // weights final:LOG: the finished session's w_final, on its world, rules and lattice unless given
  std::optional<learning::FinalSpecification> final_spec;
  if (f.weights.rfind("final:", 0) == 0) final_spec = learning::read_final_specification(f.weights.substr(6));
  std::string world_path = f.world;
  if (final_spec && !final_spec->world().empty()) {
    if (world_path.empty()) {
      world_path = final_spec->world();
    } else if (fs::weakly_canonical(world_path) != fs::weakly_canonical(final_spec->world())) {
      throw InputError("--weights " + f.weights + ": that session was learned on world " + final_spec->world() +
                       ", not " + world_path + "; drop --world or pass that world");
    }
  }
  s->world = load_world(world_path.empty() ? default_world_dir() : world_path);

  // the robot
  models::RobotLoadOptions ro;
  for (const auto& p : f.packages) {
    const auto eq = p.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw InputError("--package " + p + ": expected NAME=DIR, e.g. turtlebot3_description=/path/to/folder");
    }
    ro.packages.add_package(p.substr(0, eq), p.substr(eq + 1));
  }
  for (const auto& root : f.package_path) ro.packages.add_root(root);
  ro.fallback_wheel_speed_radps = f.wheel_speed_limit;
  ro.max_accel_mps2 = f.max_accel;
  if (!(f.max_accel > 0)) throw InputError("--max-accel must be positive [m/s^2]");
  s->robot = models::load_diffdrive_urdf(f.robot.empty() ? models::default_robot_urdf() : f.robot, ro);

  // the rules: explicit, or the world's default
  s->rules_path = f.rules;
  if (s->rules_path.empty()) {
    s->rules_path = default_rules_file(s->world.dir);
  }
  if (f.rules.empty() && final_spec && !final_spec->rules_yaml().empty()) {
    s->rules_path = final_spec->log_path + " (rules of the session)";
    s->rules = parse_rules(final_spec->rules_yaml(), s->rules_path);
  } else if (!s->rules_path.empty()) {
    s->rules = load_rules(s->rules_path);
  }

  // the graph for this robot: its clearance and a speed it can hold while turning
  LatticeOptions lo;
  lo.spacing_m = f.lattice_m;
  lo.robot_radius_m = f.radius_m > 0 ? f.radius_m : s->robot.footprint_radius_m + 0.02;
  lo.v_max_mps = f.v_max_mps > 0 ? f.v_max_mps : std::min(1.0, 0.8 * s->robot.max_speed_mps());
  if (final_spec && final_spec->context.contains("lattice")) {
    // the session's own graph, so that w_final means what it meant there (bounds, edge times)
    const nlohmann::json& l = final_spec->context["lattice"];
    lo.spacing_m = l.value("spacing_m", lo.spacing_m);
    if (!(f.radius_m > 0)) lo.robot_radius_m = l.value("robot_radius_m", lo.robot_radius_m);
    if (!(f.v_max_mps > 0)) lo.v_max_mps = l.value("v_max_mps", lo.v_max_mps);
    lo.connectivity = l.value("connectivity", lo.connectivity);
  }
  if (lo.v_max_mps > s->robot.max_speed_mps()) {
    throw InputError("--v-max " + std::to_string(lo.v_max_mps) + " m/s exceeds the robot's top speed of " +
                     std::to_string(s->robot.max_speed_mps()) + " m/s (wheel limit x radius)");
  }
  s->graph = build_lattice_graph(s->world, lo);
  s->constraints = build_constraints(s->graph, s->rules, {});
  for (const auto& w : s->graph.warnings()) std::fprintf(stderr, "aplnav: warning: %s\n", w.c_str());
  for (const auto& w : s->constraints.warnings()) std::fprintf(stderr, "aplnav: warning: %s\n", w.c_str());
  if (final_spec) {
    const Eigen::VectorXd w = learning::final_weights_for(*final_spec, s->constraints);
    s->w.assign(w.data(), w.data() + w.size());
  } else {
    s->w = weights_from_spec(s->constraints, f.weights);
  }

  // the scene, in the given folder or a temporary one
  s->scene_dir = f.scene_dir;
  if (s->scene_dir.empty()) {
    s->scene_dir = (fs::temp_directory_path() / ("aplnav-sim-" + std::to_string(::getpid()))).string();
    s->remove_scene = true;
  }
  sim::SceneOptions so;
  so.timestep_s = f.timestep_s;
  so.obstacle_height_m = f.obstacle_height_m;
  so.wall_height_m = f.wall_height_m;
  if (!(f.obstacle_height_m > 0) || !(f.wall_height_m > 0)) throw InputError("--obstacle-height and --wall-height must be positive [m]");
  so.overlays = render::rule_floor_overlays(s->rules);
  s->scene = sim::write_scene(s->world, s->robot, so, s->scene_dir);
  return s;
}

int resolve_vertex(const Setup& s, const std::string& spec, const char* flag) {
  return resolve_endpoint(s.graph, spec, flag, s.world.name);
}

// The planner's optimal path as the controller's input.
sim::PlannedPath plan(const Setup& s, int source, int target, SearchWorkspace& ws, double* planner_time_s) {
  const auto path = shortest_path(s.graph, s.constraints, s.w, source, target, ws);
  APLNAV_DEMAND(path.has_value());  // the graph is strongly connected
  if (planner_time_s) *planner_time_s = path->time_s;
  sim::PlannedPath p;
  const auto wps = waypoints(s.graph, *path);
  for (std::size_t i = 0; i < wps.size(); ++i) {
    p.points.push_back(wps[i].position_m);
    if (i + 1 < wps.size()) p.segment_speed_mps.push_back(wps[i].speed_mps);
  }
  return p;
}

// time driven on half-speed segments and their planned time
void half_speed_times(const sim::PlannedPath& p, const sim::RunSummary& r, double v_max, double& executed,
                      double& planned) {
  executed = planned = 0;
  for (std::size_t i = 0; i < p.segment_speed_mps.size(); ++i) {
    if (p.segment_speed_mps[i] < 0.75 * v_max) {
      executed += r.segment_time_s[i];
      planned += (p.points[i + 1] - p.points[i]).norm() / p.segment_speed_mps[i];
    }
  }
}

nlohmann::ordered_json summary_json(const sim::RunSummary& r) {
  nlohmann::ordered_json j;
  j["outcome"] = sim::to_string(r.outcome);
  j["executed_time_s"] = r.executed_time_s;
  j["planned_time_s"] = r.planned_time_s;
  j["time_ratio"] = r.executed_time_s / r.planned_time_s;
  j["path_length_m"] = r.path_length_m;
  j["driven_distance_m"] = r.driven_distance_m;
  j["cross_track_max_m"] = r.cross_track_max_m;
  j["cross_track_mean_m"] = r.cross_track_mean_m;
  j["collisions"] = r.collisions;
  j["collision_time_s"] = r.collision_time_s;
  j["goal_error_m"] = r.goal_error_m;
  j["mujoco_warnings"] = r.mujoco_warnings;
  return j;
}

struct RunFlags {
  SimFlags common;
  std::string from, to, out, path_csv;
};

int run_sim(const RunFlags& f) {
  sim::MujocoMessageGuard guard;
  if (f.path_csv.empty() == (f.from.empty() || f.to.empty())) {
    throw InputError("sim run needs either --from and --to (a planned task) or --path FILE (a given path)");
  }
  const auto s = load_setup(f.common);
  sim::PlannedPath path;
  if (!f.path_csv.empty()) {
    path = sim::load_planned_path_csv(f.path_csv);
  } else {
    SearchWorkspace ws;
    path = plan(*s, resolve_vertex(*s, f.from, "--from"), resolve_vertex(*s, f.to, "--to"), ws, nullptr);
  }

  // execute
  sim::Simulation simulation(s->scene.xml_path, s->robot);
  sim::RunOptions ro;
  ro.stop_on_collision = f.common.stop_on_collision;
  const auto t0 = std::chrono::steady_clock::now();
  const sim::RunResult r = simulation.run(path, ro);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!f.out.empty()) sim::write_trajectory_csv(r.trajectory, f.out);
  double half_exec = 0, half_plan = 0;
  half_speed_times(path, r.summary, s->graph.options().v_max_mps, half_exec, half_plan);
  const auto& sum = r.summary;
  const bool ok = sum.outcome == sim::Outcome::kReached && sum.collisions == 0;

  if (f.common.json) {
    nlohmann::ordered_json j;
    j["world"] = s->world.name;
    j["rules"] = s->rules_path;
    j["weights"] = f.common.weights;
    j["robot"] = s->robot.name;
    j["from"] = f.from;
    j["to"] = f.to;
    if (!f.path_csv.empty()) j["path"] = f.path_csv;
    j["summary"] = summary_json(sum);
    j["half_speed_executed_s"] = half_exec;
    j["half_speed_planned_s"] = half_plan;
    j["real_time_factor"] = sum.executed_time_s / wall;
    j["mujoco_messages"] = guard.warnings();
    if (!f.out.empty()) j["trajectory"] = f.out;
    std::printf("%s\n", j.dump(2).c_str());
    return ok ? 0 : 1;
  }
  const std::string task = f.path_csv.empty() ? f.from + " -> " + f.to : "path " + f.path_csv;
  std::printf("sim %s on %s (%s, weights %s), robot %s\n", task.c_str(), s->world.name.c_str(),
              s->rules_path.empty() ? "no rules" : s->rules_path.c_str(), f.common.weights.c_str(), s->robot.name.c_str());
  std::printf("  scene      %s: %d obstacle boxes, %d static geoms\n", s->scene.xml_path.c_str(), s->scene.obstacle_boxes,
              s->scene.static_geoms);
  std::printf("  path       %zu segments, %.2f m\n", path.segment_speed_mps.size(), sum.path_length_m);
  std::printf("  time       executed %.2f s, planned %.2f s (ratio %.3f)\n", sum.executed_time_s, sum.planned_time_s,
              sum.executed_time_s / sum.planned_time_s);
  if (half_plan > 0) {
    std::printf("  half speed executed %.2f s, planned %.2f s (ratio %.3f)\n", half_exec, half_plan, half_exec / half_plan);
  }
  std::printf("  cross-track max %.3f m, mean %.3f m (robot radius %.3f m)\n", sum.cross_track_max_m,
              sum.cross_track_mean_m, s->robot.footprint_radius_m);
  std::printf("  collisions %d (%.2f s in contact)\n", sum.collisions, sum.collision_time_s);
  std::printf("  goal error %.3f m\n", sum.goal_error_m);
  std::printf("  simulated  %ld steps in %.3f s wall clock (%.0fx real time)\n", sum.steps, wall,
              sum.executed_time_s / wall);
  for (const auto& w : sum.mujoco_warnings) std::printf("  MuJoCo warning: %s\n", w.c_str());
  for (const auto& w : guard.warnings()) std::printf("  MuJoCo message: %s\n", w.c_str());
  if (!f.out.empty()) std::printf("  trajectory %s (%zu samples)\n", f.out.c_str(), r.trajectory.size());
  std::printf("outcome %s\n", sim::to_string(sum.outcome));
  return ok ? 0 : 1;
}

struct BatchFlags {
  SimFlags common;
  int jobs = 2;
  std::string out_dir;
};

int run_batch(const BatchFlags& f) {
  sim::MujocoMessageGuard guard;
  const auto s = load_setup(f.common);
  const auto& tasks = s->graph.tasks();
  if (tasks.empty()) throw InputError("world '" + s->world.name + "' has no tasks to execute");
  if (f.jobs < 1) throw InputError("--jobs must be at least 1");
  if (!f.out_dir.empty()) fs::create_directories(f.out_dir);

  // plan every task, then one simulation per worker (models compiled one after the other)
  std::vector<sim::PlannedPath> paths;
  SearchWorkspace ws;
  for (const auto& t : tasks) paths.push_back(plan(*s, t.source, t.target, ws, nullptr));
  const int workers = std::min<int>(f.jobs, static_cast<int>(tasks.size()));
  std::vector<std::unique_ptr<sim::Simulation>> sims;
  for (int i = 0; i < workers; ++i) sims.push_back(std::make_unique<sim::Simulation>(s->scene.xml_path, s->robot));

  // execute in parallel; results by task index, so the output does not depend on the schedule
  std::vector<sim::RunSummary> results(tasks.size());
  std::atomic<std::size_t> next{0};
  sim::RunOptions ro;
  ro.stop_on_collision = f.common.stop_on_collision;
  const auto t0 = std::chrono::steady_clock::now();
  auto worker = [&](int id) {
    for (std::size_t i = next++; i < tasks.size(); i = next++) {
      sim::RunResult r = sims[id]->run(paths[i], ro);
      if (!f.out_dir.empty()) {
        std::string name = tasks[i].name;
        for (char& c : name) c = (c == '>' || c == '/' || c == ' ') ? '_' : c;
        sim::write_trajectory_csv(r.trajectory, (fs::path(f.out_dir) / (name + ".csv")).string());
      }
      results[i] = std::move(r.summary);
    }
  };
  std::vector<std::thread> threads;
  for (int i = 0; i < workers; ++i) threads.emplace_back(worker, i);
  for (auto& t : threads) t.join();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // summary
  int reached = 0, clean = 0, collisions = 0;
  double ratio_sum = 0, ratio_max = 0, xte_max = 0, xte_mean_sum = 0, sim_time = 0;
  for (const auto& r : results) {
    reached += r.outcome == sim::Outcome::kReached;
    clean += r.outcome == sim::Outcome::kReached && r.collisions == 0;
    collisions += r.collisions;
    const double ratio = r.executed_time_s / r.planned_time_s;
    ratio_sum += ratio;
    ratio_max = std::max(ratio_max, ratio);
    xte_max = std::max(xte_max, r.cross_track_max_m);
    xte_mean_sum += r.cross_track_mean_m;
    sim_time += r.executed_time_s;
  }
  const double n = static_cast<double>(results.size());
  if (f.common.json) {
    nlohmann::ordered_json j;
    j["world"] = s->world.name;
    j["rules"] = s->rules_path;
    j["weights"] = f.common.weights;
    j["robot"] = s->robot.name;
    j["tasks"] = results.size();
    j["reached"] = reached;
    j["reached_without_collision"] = clean;
    j["collisions"] = collisions;
    j["time_ratio_mean"] = ratio_sum / n;
    j["time_ratio_max"] = ratio_max;
    j["cross_track_max_m"] = xte_max;
    j["cross_track_mean_m"] = xte_mean_sum / n;
    j["simulated_s"] = sim_time;
    j["wall_s"] = wall;
    nlohmann::ordered_json per = nlohmann::ordered_json::array();
    for (std::size_t i = 0; i < results.size(); ++i) {
      auto t = summary_json(results[i]);
      t["task"] = tasks[i].name;
      per.push_back(t);
    }
    j["runs"] = per;
    std::printf("%s\n", j.dump(2).c_str());
    return clean == static_cast<int>(results.size()) ? 0 : 1;
  }
  std::printf("sim batch on %s (%s, weights %s), robot %s, %zu tasks, %d worker%s\n", s->world.name.c_str(),
              s->rules_path.empty() ? "no rules" : s->rules_path.c_str(), f.common.weights.c_str(),
              s->robot.name.c_str(), results.size(), workers, workers == 1 ? "" : "s");
  std::printf("  %-28s %-9s %9s %9s %6s %8s %8s %4s\n", "task", "outcome", "exec [s]", "plan [s]", "ratio", "xte max",
              "xte mean", "coll");
  for (std::size_t i = 0; i < results.size(); ++i) {
    const auto& r = results[i];
    std::printf("  %-28s %-9s %9.2f %9.2f %6.3f %8.3f %8.3f %4d\n", tasks[i].name.c_str(), sim::to_string(r.outcome),
                r.executed_time_s, r.planned_time_s, r.executed_time_s / r.planned_time_s, r.cross_track_max_m,
                r.cross_track_mean_m, r.collisions);
  }
  std::printf("  reached %d of %zu (%d without collision), %d collisions\n", reached, results.size(), clean, collisions);
  std::printf("  time ratio executed/planned: mean %.3f, max %.3f\n", ratio_sum / n, ratio_max);
  std::printf("  cross-track: max %.3f m, mean %.3f m\n", xte_max, xte_mean_sum / n);
  std::printf("  simulated %.1f s in %.2f s wall clock (%.0fx real time)\n", sim_time, wall, sim_time / wall);
  for (const auto& w : guard.warnings()) std::printf("  MuJoCo message: %s\n", w.c_str());
  return clean == static_cast<int>(results.size()) ? 0 : 1;
}

int run_scene(const SimFlags& f) {
  const auto s = load_setup(f);
  std::printf("wrote %s (%d obstacle boxes from merged grid cells, %d areas, %d rule overlays, %d prop geoms, %d "
              "static geoms); open it with `mujoco-simulate %s`\n",
              s->scene.xml_path.c_str(), s->scene.obstacle_boxes, s->scene.area_geoms, s->scene.overlay_geoms,
              s->scene.prop_geoms, s->scene.static_geoms, s->scene.xml_path.c_str());
  return 0;
}

}  // namespace

void add_sim_commands(CLI::App& app, Action& action) {
  CLI::App* sim = app.add_subcommand("sim", "Execute planned paths with the robot in MuJoCo (headless)");
  sim->require_subcommand(1);

  // sim run
  auto run = std::make_shared<RunFlags>();
  CLI::App* r = sim->add_subcommand("run", "Plan one task (or take --path) and drive it; exit 0 if the goal is reached "
                                         "without collision");
  add_sim_flags(r, run->common, true);
  r->add_option("--from", run->from, "Start: an area id or x,y [m]");
  r->add_option("--to", run->to, "Goal: an area id or x,y [m]");
  r->add_option("--path", run->path_csv,
                "Drive this path instead of planning one: CSV lines x_m,y_m,speed_mps (speed of the segment "
                "starting there)");
  r->add_option("-o,--out", run->out,
                "Trajectory CSV: t_s,x_m,y_m,theta_rad,v_mps,omega_radps,wheel_left_radps,wheel_right_radps,"
                "path_index,cross_track_m");
  r->callback([run, &action] { action = [run] { return run_sim(*run); }; });

  // sim batch
  auto batch = std::make_shared<BatchFlags>();
  CLI::App* b = sim->add_subcommand("batch", "Drive every task of the world in parallel and summarise");
  add_sim_flags(b, batch->common, true);
  b->add_option("-j,--jobs", batch->jobs, "Parallel simulations")->capture_default_str();
  b->add_option("--out-dir", batch->out_dir, "Write each task's trajectory CSV here");
  b->callback([batch, &action] { action = [batch] { return run_batch(*batch); }; });

  // sim scene
  auto scene = std::make_shared<SimFlags>();
  CLI::App* sc = sim->add_subcommand("scene", "Write the MJCF scene of a world, its rules and the robot");
  add_sim_flags(sc, *scene, false);
  sc->callback([scene, &action] {
    action = [scene] {
      if (scene->scene_dir.empty()) throw InputError("sim scene needs --scene-dir DIR to write the scene into");
      return run_scene(*scene);
    };
  });
}

}  // namespace aplnav::app
