// `aplnav sim run`, `aplnav sim batch` and `aplnav sim scene`: planned paths executed by the robot in
// MuJoCo. The planner gives the path (as `aplnav plan` does), sim/ builds the scene and drives it.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "app/flags.h"
#include "models/robot_model.h"
#include "planner/lattice_graph.h"
#include "planner/scenario.h"
#include "planner/search.h"
#include "sim/batch.h"
#include "sim/scene_builder.h"
#include "sim/simulation.h"
#include "worlds/errors.h"
#include "worlds/input_file.h"

namespace aplnav::app {
namespace {

namespace fs = std::filesystem;
using namespace aplnav::planner;

// what became of the grid's obstacles in the scene
std::string obstacles_text(const sim::SceneInfo& scene) {
  char buf[160];
  if (scene.height_field) {
    std::snprintf(buf, sizeof buf, "obstacles as one height field of %d x %d corners (faces at most %.1f mm beyond the cells)",
                  scene.height_field_cols, scene.height_field_rows, 1e3 * scene.height_field_dilation_m);
  } else {
    std::snprintf(buf, sizeof buf, "%d obstacle boxes from merged grid cells (%d cells the chassis cannot touch filled in)",
                  scene.obstacle_boxes, scene.filled_cells);
  }
  return buf;
}

// Flags shared by the sim commands.
struct SimFlags {
  ScenarioFlags scenario;
  std::string weights = "initial";
  RobotFlags robot;
  SceneFlags scene;
  std::string scene_dir;
  bool stop_on_collision = false;
  bool json = false;
};

void add_sim_flags(CLI::App* cmd, SimFlags& f, bool with_task_flags) {
  f.scenario.radius_m = 0;   // the robot's footprint radius + 2 cm
  f.scenario.v_max_mps = 0;  // min(1.0, 80% of the robot's top speed)
  ScenarioFlagSet set;
  set.robot = true;
  add_scenario_flags(cmd, f.scenario, set);
  cmd->add_option("--weights", f.weights,
                  "initial (penalties at u, rewards at l), base (w = 0), a JSON weights file, or final:LOG "
                  "(the same as --session LOG)")
      ->capture_default_str();
  add_robot_flags(cmd, f.robot);
  cmd->add_option("--scene-dir", f.scene_dir, "Keep the generated MJCF scene (scene.xml, meshes/) in this folder");
  add_scene_flags(cmd, f.scene);
  if (with_task_flags) cmd->add_flag("--stop-on-collision", f.stop_on_collision, "End a run at its first collision");
  cmd->add_flag("--json", f.json, "Print JSON instead of text");
}

// Everything a run needs: the robot, the scenario planned for it, the weights and the scene.
struct Setup {
  models::DiffDriveRobot robot;
  std::optional<Scenario> scenario;
  Weights w;
  std::string weights;  // as given
  std::unique_ptr<SceneDir> scene_dir;
  sim::SceneInfo scene;
};

std::unique_ptr<Setup> load_setup(const SimFlags& f, const CLI::App& cmd) {
  auto s = std::make_unique<Setup>();
  s->robot = load_robot(f.robot);

  // the scenario for this robot: a finished session's (--session or --weights final:LOG), or the flags'
  ScenarioFlags sf = f.scenario;
  s->weights = f.weights;
  if (f.weights.rfind("final:", 0) == 0) {
    if (!sf.session.empty()) throw InputError("--weights final:LOG and --session LOG name the same thing; give one");
    sf.session = f.weights.substr(6);
  } else if (!sf.session.empty()) {
    if (cmd.count("--weights") > 0) throw InputError("--session gives the final weights w_final; drop --weights");
    s->weights = "final:" + sf.session;
  }
  // the clearance: the robot's chassis plus the tracker's cross-track bound, unless --radius or a
  // session's lattice says otherwise (then a smaller one is worth a warning)
  const double clearance = sim::planning_clearance_m(s->robot);
  if (sf.session.empty() && sf.radius_m <= 0) sf.radius_m = clearance;
  std::optional<SessionInput> session;
  s->scenario = load_scenario(sf, cmd, &session, s->robot.footprint_radius_m, s->robot.max_speed_mps());
  const Scenario& sc = *s->scenario;
  if (sc.lattice().robot_radius_m < clearance - 1e-9) {
    std::fprintf(stderr,
                 "aplnav: warning: the lattice keeps %.3f m from obstacles, less than robot %s needs (%.3f m: "
                 "footprint radius %.3f m + the tracker's cross-track bound and slack %.3f m); the robot may touch obstacles "
                 "(give --radius %.3f or more)\n",
                 sc.lattice().robot_radius_m, s->robot.name.c_str(), clearance, s->robot.footprint_radius_m,
                 clearance - s->robot.footprint_radius_m, clearance);
  }
  if (sc.lattice().v_max_mps > s->robot.max_speed_mps()) {
    throw InputError("--v-max " + std::to_string(sc.lattice().v_max_mps) + " m/s exceeds the robot's top speed of " +
                     std::to_string(s->robot.max_speed_mps()) + " m/s (wheel limit x radius)");
  }
  s->w = session ? session->final_weights() : sc.weights(f.weights);

  // the scene, in the given folder or a temporary one
  s->scene_dir = std::make_unique<SceneDir>(f.scene_dir, "aplnav-sim");
  s->scene = sim::write_scene(sc.world(), s->robot, scene_options(f.scene, sc.rules()), s->scene_dir->path());
  return s;
}

// The planner's optimal path as the controller's input.
sim::PlannedPath plan(const Setup& s, int source, int target, SearchWorkspace& ws) {
  const Path path = s.scenario->plan(s.w, source, target, ws);
  sim::PlannedPath p;
  const auto wps = waypoints(s.scenario->graph(), path);
  for (std::size_t i = 0; i < wps.size(); ++i) {
    p.points.push_back(wps[i].position_m);
    if (i + 1 < wps.size()) p.segment_speed_mps.push_back(wps[i].speed_mps);
  }
  return p;
}

// The planned path with legs from the requested start to its vertex and from the goal's vertex to the
// requested goal, so that the robot drives to (and is judged at) the point asked for. Each leg runs at
// the speed of the path's first or last edge and must keep the lattice's clearance.
// @throws InputError naming the flag when a leg would come closer to an obstacle than the clearance.
sim::PlannedPath with_legs(const Scenario& sc, sim::PlannedPath path, const Scenario::Endpoint& from,
                           const Scenario::Endpoint& to, const std::string& from_flag = "--from",
                           const std::string& to_flag = "--to") {
  const double clearance = sc.lattice().robot_radius_m;
  auto check = [&](const Scenario::Endpoint& e, const std::string& flag, const Vec2& a, const Vec2& b) {
    if (segment_clear(sc.world(), a, b, clearance)) return;
    char text[512];
    std::snprintf(text, sizeof text,
                  "%s: the robot cannot drive between the point (%.3f, %.3f) and its lattice vertex (%.3f, %.3f), "
                  "%.3f m away, keeping %.3f m (its clearance) from obstacles; move the point into open space",
                  flag.c_str(), e.requested.x(), e.requested.y(), e.snapped.x(), e.snapped.y(), e.snap_m, clearance);
    throw InputError(e.area.empty() ? text : std::string(text) + " (area '" + e.area + "', its point of interest)");
  };
  if (from.snap_m > 1e-9) {
    check(from, from_flag, from.requested, from.snapped);
    path.points.insert(path.points.begin(), from.requested);
    path.segment_speed_mps.insert(path.segment_speed_mps.begin(),
                                  path.segment_speed_mps.empty() ? sc.lattice().v_max_mps : path.segment_speed_mps.front());
  }
  if (to.snap_m > 1e-9) {
    check(to, to_flag, to.snapped, to.requested);
    path.segment_speed_mps.push_back(path.segment_speed_mps.empty() ? sc.lattice().v_max_mps : path.segment_speed_mps.back());
    path.points.push_back(to.requested);
  }
  return path;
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

int run_sim(const RunFlags& f, const CLI::App& cmd) {
  sim::MujocoMessageGuard guard;
  if (f.path_csv.empty() == (f.from.empty() || f.to.empty())) {
    throw InputError("sim run needs either --from and --to (a planned task) or --path FILE (a given path)");
  }
  const auto s = load_setup(f.common, cmd);
  const Scenario& sc = *s->scenario;
  sim::PlannedPath path;
  std::optional<Scenario::Endpoint> from, to;  // planned tasks: where the endpoints snapped
  double lattice_time_s = 0;                   // planned tasks: the lattice path's time, without the legs
  if (!f.path_csv.empty()) {
    reject_non_regular_file(f.path_csv, "--path file");
    path = sim::load_planned_path_csv(f.path_csv);
    // the reader takes any numbers (nan included); a point off the map cannot be driven to
    for (std::size_t i = 0; i < path.points.size(); ++i) {
      const Vec2& p = path.points[i];
      if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !sc.world().grid.contains(p)) {
        char buf[160];
        std::snprintf(buf, sizeof buf, ": point %zu (%g, %g) ", i + 1, p.x(), p.y());
        throw InputError(f.path_csv + buf + (std::isfinite(p.x()) && std::isfinite(p.y()) ? "lies off the map, which spans " +
                         sc.world().grid.rect().describe() : std::string("is not a pair of finite numbers")) +
                         "; a path's points are x_m,y_m in the map frame");
      }
    }
  } else {
    SearchWorkspace ws;
    from = sc.endpoint(f.from, "--from");
    to = sc.endpoint(f.to, "--to");
    if (from->vertex == to->vertex && (from->requested - to->requested).norm() < 1e-9) {
      throw InputError("--from and --to name the same point; give two different endpoints");
    }
    sim::PlannedPath lattice_path = plan(*s, from->vertex, to->vertex, ws);
    lattice_time_s = lattice_path.planned_time_s();
    path = with_legs(sc, std::move(lattice_path), *from, *to);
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
  sim::half_speed_times(path, r.summary, sc.lattice().v_max_mps, half_exec, half_plan);
  const auto& sum = r.summary;
  const bool ok = sum.outcome == sim::Outcome::kReached && sum.collisions == 0;
  // a planned task's path ends at the goal asked for, so the goal error is measured to it
  const double tolerance = sim::default_tracker_params(s->robot).goal_tolerance_m;

  if (f.common.json) {
    nlohmann::ordered_json j;
    j["world"] = sc.world().name;
    j["rules"] = sc.rules_path();
    j["weights"] = s->weights;
    j["robot"] = s->robot.name;
    j["from"] = f.from;
    j["to"] = f.to;
    if (!f.path_csv.empty()) j["path"] = f.path_csv;
    if (from && to) {
      auto snap = [](const Scenario::Endpoint& e) {
        return nlohmann::ordered_json{{"requested", {e.requested.x(), e.requested.y()}},
                                      {"snapped", {e.snapped.x(), e.snapped.y()}},
                                      {"distance_m", e.snap_m}};
      };
      j["from_snap"] = snap(*from);
      j["to_snap"] = snap(*to);
      j["goal_error_requested_m"] = sum.goal_error_m;
      j["lattice_planned_time_s"] = lattice_time_s;  // summary.planned_time_s adds the legs
    }
    j["summary"] = summary_json(sum);
    j["goal_tolerance_m"] = tolerance;
    j["clearance_m"] = sc.lattice().robot_radius_m;
    j["obstacle_boxes"] = s->scene.obstacle_boxes;
    j["obstacle_height_field"] = s->scene.height_field;
    j["half_speed_executed_s"] = half_exec;
    j["half_speed_planned_s"] = half_plan;
    j["real_time_factor"] = sum.executed_time_s / wall;
    j["mujoco_messages"] = guard.warnings();
    if (!f.out.empty()) j["trajectory"] = f.out;
    std::printf("%s\n", j.dump(2).c_str());
    return ok ? 0 : 1;
  }
  const std::string task = f.path_csv.empty() ? f.from + " -> " + f.to : "path " + f.path_csv;
  std::printf("sim %s on %s (%s, weights %s), robot %s\n", task.c_str(), sc.world().name.c_str(),
              rules_label(sc).c_str(), s->weights.c_str(), s->robot.name.c_str());
  std::printf("  scene      %s: %s, %d static geoms\n", s->scene.xml_path.c_str(), obstacles_text(s->scene).c_str(),
              s->scene.static_geoms);
  std::printf("  path       %zu segments, %.2f m\n", path.segment_speed_mps.size(), sum.path_length_m);
  std::printf("  time       executed %.2f s, planned %.2f s (ratio %.3f)\n", sum.executed_time_s, sum.planned_time_s,
              sum.executed_time_s / sum.planned_time_s);
  if (half_plan > 0) {
    std::printf("  half speed executed %.2f s, planned %.2f s (ratio %.3f)\n", half_exec, half_plan, half_exec / half_plan);
  }
  std::printf("  cross-track max %.3f m, mean %.3f m (robot radius %.3f m, bound %.3f m, clearance %.3f m)\n",
              sum.cross_track_max_m, sum.cross_track_mean_m, s->robot.footprint_radius_m,
              sim::default_tracker_params(s->robot).cross_track_bound_m, sc.lattice().robot_radius_m);
  std::printf("  collisions %d (%.2f s in contact)\n", sum.collisions, sum.collision_time_s);
  if (from && to) {
    std::printf("  endpoints  from (%.3f, %.3f) snapped %.3f m to vertex %d, to (%.3f, %.3f) snapped %.3f m to vertex %d\n",
                from->requested.x(), from->requested.y(), from->snap_m, from->vertex, to->requested.x(),
                to->requested.y(), to->snap_m, to->vertex);
    std::printf("  goal error %.3f m to the goal asked for (tolerance %.3f m)\n", sum.goal_error_m, tolerance);
  } else {
    std::printf("  goal error %.3f m to the path's end (tolerance %.3f m)\n", sum.goal_error_m, tolerance);
  }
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

int run_batch(const BatchFlags& f, const CLI::App& cmd) {
  sim::MujocoMessageGuard guard;
  const auto s = load_setup(f.common, cmd);
  const Scenario& sc = *s->scenario;
  const auto& tasks = sc.graph().tasks();
  if (tasks.empty()) throw InputError("world '" + sc.world().name + "' has no tasks to execute");
  if (f.jobs < 1) throw InputError("--jobs must be at least 1");
  if (!f.out_dir.empty()) fs::create_directories(f.out_dir);

  // plan every task, then drive them in parallel, each trajectory written as its run ends
  std::vector<sim::PlannedPath> paths;
  SearchWorkspace ws;
  // each run starts at its start area's point of interest and is judged at its goal area's, as `sim run`
  for (const auto& t : tasks) {
    const auto& areas = sc.world().areas;
    const std::string start = "task " + t.name + " start", goal = "task " + t.name + " goal";
    const Scenario::Endpoint from = sc.endpoint(areas[t.from_area].id, start);
    const Scenario::Endpoint to = sc.endpoint(areas[t.to_area].id, goal);
    paths.push_back(with_legs(sc, plan(*s, from.vertex, to.vertex, ws), from, to, start, goal));
  }
  sim::BatchOptions bo;
  bo.jobs = f.jobs;
  bo.run.stop_on_collision = f.common.stop_on_collision;
  const int workers = std::min<int>(f.jobs, static_cast<int>(tasks.size()));
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<sim::RunSummary> results =
      sim::run_batch(s->scene.xml_path, s->robot, paths, bo, [&](std::size_t i, const sim::RunResult& r) {
        if (f.out_dir.empty()) return;
        std::string name = tasks[i].name;
        for (char& c : name) c = (c == '>' || c == '/' || c == ' ') ? '_' : c;
        sim::write_trajectory_csv(r.trajectory, (fs::path(f.out_dir) / (name + ".csv")).string());
      });
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const sim::BatchFigures b = sim::batch_figures(results);
  const bool ok = b.reached_without_collision == b.runs;

  if (f.common.json) {
    nlohmann::ordered_json j;
    j["world"] = sc.world().name;
    j["rules"] = sc.rules_path();
    j["weights"] = s->weights;
    j["robot"] = s->robot.name;
    j["tasks"] = results.size();
    j["reached"] = b.reached;
    j["reached_without_collision"] = b.reached_without_collision;
    j["collisions"] = b.collisions;
    j["time_ratio_mean"] = b.time_ratio_mean;
    j["time_ratio_max"] = b.time_ratio_max;
    j["cross_track_max_m"] = b.cross_track_max_m;
    j["cross_track_mean_m"] = b.cross_track_mean_m;
    j["simulated_s"] = b.simulated_s;
    j["wall_s"] = wall;
    nlohmann::ordered_json per = nlohmann::ordered_json::array();
    for (std::size_t i = 0; i < results.size(); ++i) {
      auto t = summary_json(results[i]);
      t["task"] = tasks[i].name;
      per.push_back(t);
    }
    j["runs"] = per;
    std::printf("%s\n", j.dump(2).c_str());
    return ok ? 0 : 1;
  }
  std::printf("sim batch on %s (%s, weights %s), robot %s, %zu tasks, %d worker%s\n", sc.world().name.c_str(),
              rules_label(sc).c_str(), s->weights.c_str(), s->robot.name.c_str(), results.size(), workers,
              workers == 1 ? "" : "s");
  std::printf("  %-28s %-9s %9s %9s %6s %8s %8s %4s\n", "task", "outcome", "exec [s]", "plan [s]", "ratio", "xte max",
              "xte mean", "coll");
  for (std::size_t i = 0; i < results.size(); ++i) {
    const auto& r = results[i];
    std::printf("  %-28s %-9s %9.2f %9.2f %6.3f %8.3f %8.3f %4d\n", tasks[i].name.c_str(), sim::to_string(r.outcome),
                r.executed_time_s, r.planned_time_s, r.executed_time_s / r.planned_time_s, r.cross_track_max_m,
                r.cross_track_mean_m, r.collisions);
  }
  std::printf("  reached %d of %zu (%d without collision), %d collisions\n", b.reached, results.size(),
              b.reached_without_collision, b.collisions);
  std::printf("  time ratio executed/planned: mean %.3f, max %.3f\n", b.time_ratio_mean, b.time_ratio_max);
  std::printf("  cross-track: max %.3f m, mean %.3f m\n", b.cross_track_max_m, b.cross_track_mean_m);
  std::printf("  simulated %.1f s in %.2f s wall clock (%.0fx real time)\n", b.simulated_s, wall, b.simulated_s / wall);
  for (const auto& w : guard.warnings()) std::printf("  MuJoCo message: %s\n", w.c_str());
  return ok ? 0 : 1;
}

int run_scene(const SimFlags& f, const CLI::App& cmd) {
  const auto s = load_setup(f, cmd);
  std::printf("wrote %s (%s, %d areas, %d rule overlays, %d prop geoms, %d "
              "static geoms); open it with `mujoco-simulate %s`\n",
              s->scene.xml_path.c_str(), obstacles_text(s->scene).c_str(), s->scene.area_geoms, s->scene.overlay_geoms,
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
  r->callback([run, r, &action] { action = [run, r] { return run_sim(*run, *r); }; });

  // sim batch
  auto batch = std::make_shared<BatchFlags>();
  CLI::App* b = sim->add_subcommand("batch", "Drive every task of the world in parallel and summarise");
  add_sim_flags(b, batch->common, true);
  b->add_option("-j,--jobs", batch->jobs, "Parallel simulations")->capture_default_str();
  b->add_option("--out-dir", batch->out_dir, "Write each task's trajectory CSV here");
  b->callback([batch, b, &action] { action = [batch, b] { return run_batch(*batch, *b); }; });

  // sim scene
  auto scene = std::make_shared<SimFlags>();
  CLI::App* sc = sim->add_subcommand("scene", "Write the MJCF scene of a world, its rules and the robot");
  add_sim_flags(sc, *scene, false);
  sc->callback([scene, sc, &action] {
    action = [scene, sc] {
      if (scene->scene_dir.empty()) throw InputError("sim scene needs --scene-dir DIR to write the scene into");
      return run_scene(*scene, *sc);
    };
  });
}

}  // namespace aplnav::app
