// Speed of the simulation (issue 5): a facility task at least 200x faster than real time; controller
// and logging at most 20% over bare mj_step on the same model and trajectory (both timed in one
// benchmark); the facility's MJCF generated in at most 1 s.
#include <chrono>
#include <cmath>
#include <filesystem>
#include <random>

#include <benchmark/benchmark.h>

#include "models/robot_model.h"
#include "planner/lattice_graph.h"
#include "planner/constraints.h"
#include "planner/scenario.h"
#include "worlds/rules.h"
#include "planner/search.h"
#include "sim/scene_builder.h"
#include "sim/simulation.h"
#include "worlds/world.h"

namespace {

namespace fs = std::filesystem;
using namespace aplnav;

// The facility, our robot, its scene and the initial-specification path storage_a -> dock_1 under
// the typical rule set (the task the end-to-end test drives).
struct FacilityTask {
  models::DiffDriveRobot robot = models::load_diffdrive_urdf(models::default_robot_urdf());
  planner::Scenario scenario = planner::Scenario::load([this] {
    planner::ScenarioOptions o;
    o.rules_path = default_world_dir() + "/rules/typical.yaml";
    o.lattice.robot_radius_m = robot.footprint_radius_m + 0.02;
    return o;
  }());
  const World& world = scenario.world();
  std::string dir = (fs::temp_directory_path() / "aplnav_sim_bench").string();
  sim::SceneInfo scene;
  sim::PlannedPath path;

  FacilityTask() {
    const planner::LatticeGraph& graph = scenario.graph();
    const planner::Path p = scenario.plan(scenario.weights("initial"), scenario.vertex("storage_a", "from"),
                                          scenario.vertex("dock_1", "to"));
    const auto wps = planner::waypoints(graph, p);
    for (std::size_t i = 0; i < wps.size(); ++i) {
      path.points.push_back(wps[i].position_m);
      if (i + 1 < wps.size()) path.segment_speed_mps.push_back(wps[i].speed_mps);
    }
    scene = sim::write_scene(world, robot, sim::SceneOptions{}, dir);
  }
};

FacilityTask& task() {
  static FacilityTask t;
  return t;
}

// a whole facility task, controller, logging and collision checks included
void BM_SimFacilityTask(benchmark::State& state) {
  FacilityTask& t = task();
  sim::Simulation simulation(t.scene.xml_path, t.robot);
  double simulated = 0, wall = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const sim::RunResult r = simulation.run(t.path);
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    simulated += r.summary.executed_time_s;
    if (r.summary.outcome != sim::Outcome::kReached) state.SkipWithError("the task was not reached");
  }
  // per wall-clock second, and per CPU second (robust on a shared, loaded machine)
  state.counters["real_time_factor"] = simulated / wall;
  state.counters["real_time_factor_cpu"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
  state.counters["simulated_s"] = simulated / static_cast<double>(state.iterations());
}
BENCHMARK(BM_SimFacilityTask)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// the same task twice per iteration: the controlled run, then bare mj_step replaying its wheel set
// points from the same start (same model, same trajectory, same contacts)
void BM_ControllerOverhead(benchmark::State& state) {
  FacilityTask& t = task();
  sim::Simulation simulation(t.scene.xml_path, t.robot);
  sim::RunOptions opt;
  opt.record_controls = true;
  const sim::RunResult recorded = simulation.run(t.path, opt);
  const sim::RunOptions plain;  // what `aplnav sim run` uses: logging at 50 Hz, no recording
  double controlled = 0, bare = 0;
  long steps = 0;
  for (auto _ : state) {
    auto t0 = std::chrono::steady_clock::now();
    const sim::RunResult r = simulation.run(t.path, plain);
    controlled += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    benchmark::DoNotOptimize(r.summary.steps);
    simulation.reset(t.path.points[0].x(), t.path.points[0].y(),
                     std::atan2(t.path.points[1].y() - t.path.points[0].y(), t.path.points[1].x() - t.path.points[0].x()));
    t0 = std::chrono::steady_clock::now();
    simulation.replay(recorded.controls);
    bare += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    steps += static_cast<long>(recorded.controls.size());
  }
  state.counters["bare_us_per_step"] = 1e6 * bare / static_cast<double>(steps);
  state.counters["controlled_us_per_step"] = 1e6 * controlled / static_cast<double>(steps);
  state.counters["overhead_pct"] = 100.0 * (controlled - bare) / bare;
}
BENCHMARK(BM_ControllerOverhead)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// the facility's MJCF with rule overlays, meshes converted afresh every time (cold cache)
void BM_FacilityMjcf(benchmark::State& state) {
  FacilityTask& t = task();
  sim::SceneOptions opt;
  for (const auto& r : t.scenario.rules().rules) {
    sim::Overlay o;
    o.name = r.id;
    o.polygon = r.polygon;
    opt.overlays.push_back(o);
  }
  const std::string dir = (fs::temp_directory_path() / "aplnav_sim_bench_mjcf").string();
  for (auto _ : state) {
    fs::remove_all(dir);
    const sim::SceneInfo info = sim::write_scene(t.world, t.robot, opt, dir);
    benchmark::DoNotOptimize(info.static_geoms);
  }
}
BENCHMARK(BM_FacilityMjcf)->Unit(benchmark::kMillisecond);

// the same, compiled by MuJoCo as well (what a run pays before its first step)
void BM_FacilityMjcfAndCompile(benchmark::State& state) {
  FacilityTask& t = task();
  const std::string dir = (fs::temp_directory_path() / "aplnav_sim_bench_compile").string();
  for (auto _ : state) {
    fs::remove_all(dir);
    const sim::SceneInfo info = sim::write_scene(t.world, t.robot, sim::SceneOptions{}, dir);
    sim::ModelPtr m = sim::load_mjcf(info.xml_path);
    benchmark::DoNotOptimize(m->ngeom);
  }
}
BENCHMARK(BM_FacilityMjcfAndCompile)->Unit(benchmark::kMillisecond);

// A SLAM scan with speckle (nav2_warehouse from ../shared/data, 0.05 m cells): one planned task of at
// least 8 m for our robot at the default clearance, driven with the obstacles as merged boxes (arg 0)
// or as one height field (arg 1, what ObstacleGeometry::kAuto picks here).
void BM_SimScanTask(benchmark::State& state) {
  const std::string map = std::string(APLNAV_SHARED_DATA_DIR) + "/maps/nav2_warehouse/warehouse.yaml";
  if (!fs::exists(map)) {
    state.SkipWithError("shared data absent");
    return;
  }
  static const models::DiffDriveRobot robot = models::load_diffdrive_urdf(models::default_robot_urdf());
  static const planner::Scenario sc = planner::Scenario::load([] {
    planner::ScenarioOptions o;
    o.world = std::string(APLNAV_SHARED_DATA_DIR) + "/maps/nav2_warehouse/warehouse.yaml";
    o.rules_path = "none";
    o.lattice.spacing_m = 0.25;
    o.lattice.robot_radius_m = sim::planning_clearance_m(robot);
    return o;
  }());
  sim::PlannedPath path;
  std::mt19937_64 rng(5);
  std::uniform_int_distribution<int> pick(0, sc.graph().num_vertices() - 1);
  while (path.points.empty()) {
    const int a = pick(rng), b = pick(rng);
    if ((sc.graph().position(a) - sc.graph().position(b)).norm() < 8.0) continue;
    const planner::Path p = sc.plan(sc.weights("initial"), a, b);
    if (p.edges.empty()) continue;
    for (const auto& wp : planner::waypoints(sc.graph(), p)) {
      path.points.push_back(wp.position_m);
      if (wp.speed_mps > 0) path.segment_speed_mps.push_back(wp.speed_mps);
    }
  }
  sim::SceneOptions opt;
  opt.obstacle_geometry = state.range(0) ? sim::ObstacleGeometry::kHeightField : sim::ObstacleGeometry::kBoxes;
  const std::string dir = (fs::temp_directory_path() / ("aplnav_sim_bench_scan_" + std::to_string(state.range(0)))).string();
  const sim::SceneInfo scene = sim::write_scene(sc.world(), robot, opt, dir);
  sim::Simulation simulation(scene.xml_path, robot);
  double simulated = 0, wall = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const sim::RunResult r = simulation.run(path);
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    simulated += r.summary.executed_time_s;
    if (r.summary.outcome != sim::Outcome::kReached || r.summary.collisions > 0) {
      state.SkipWithError("the task was not reached without collision");
    }
  }
  state.counters["real_time_factor"] = simulated / wall;
  state.counters["real_time_factor_cpu"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
  state.counters["obstacle_geoms"] = scene.height_field ? 1 : scene.obstacle_boxes;
}
BENCHMARK(BM_SimScanTask)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace
