// Speed of the query image (issue 6): a 1280 x 720 query image of the facility, PNG encoding included,
// in at most 300 ms and at most 1.5x a bare mjr_render + mjr_readPixels of the same scene, both timed
// in the same benchmark. The facility is the embedded one with its typical rule set; the two paths are
// a task's optimal paths under the initial and the base weights; the model is sim's scene of it.
#include <chrono>
#include <ctime>
#include <filesystem>
#include <vector>

#include <benchmark/benchmark.h>

#include "planner/constraints.h"
#include "planner/scenario.h"
#include "planner/lattice_graph.h"
#include "worlds/rules.h"
#include "planner/search.h"
#include "render/planner_drawing.h"
#include "render/query_image.h"
#include "render/world_scene.h"

namespace {

using namespace aplnav;
using Clock = std::chrono::steady_clock;

struct FacilityQuery {
  planner::Scenario scenario = planner::Scenario::load([] {
    planner::ScenarioOptions o;
    o.rules_path = default_world_dir() + "/rules/typical.yaml";
    return o;
  }());
  const World& world = scenario.world();
  render::ScratchDir dir{"aplnav-bench"};
  render::WorldModel wm = render::build_world_model(world, dir.path());
  const mjModel* model = wm.model.get();
  const planner::LatticeGraph& graph = scenario.graph();
  const RuleSet& rules = scenario.rules();
  const planner::ConstraintSet& constraints = scenario.constraints();
  render::QueryScene scene;

  FacilityQuery() {
    // the first task's paths under the initial (A) and the base (B) weights
    const planner::GraphTask& task = graph.tasks().front();
    planner::SearchWorkspace ws;
    const auto a = planner::shortest_path(graph, constraints, constraints.initial_weights(), task.source, task.target, ws);
    const auto b = planner::shortest_path(graph, constraints, constraints.base_weights(), task.source, task.target, ws);
    scene.rules = render::rule_drawings(rules);
    scene.a = render::path_drawing(graph, constraints, *a, "A");
    scene.b = render::path_drawing(graph, constraints, *b, "B");
    scene.start = graph.position(task.source);
    scene.goal = graph.position(task.target);
    scene.start_label = world.areas[task.from_area].id;
    scene.goal_label = world.areas[task.to_area].id;
    scene.subtitle = "task " + task.name;
  }
};

void BM_QueryImage1280VsBareRender(benchmark::State& state) {
  static FacilityQuery f;
  render::GlContext gl;
  render::RendererOptions options;
  options.samples = static_cast<int>(state.range(0));
  render::Renderer renderer(gl, *f.model, options);
  const std::string png = (std::filesystem::temp_directory_path() / "aplnav-bench-query.png").string();
  std::vector<unsigned char> rgb(1280 * 720 * 3);
  double query_s = 0, bare_s = 0, png_s = 0;
  for (auto _ : state) {
    // the query image: overlay, scene, panel text, read back, PNG
    const auto t0 = Clock::now();
    const render::QueryImage q = render::render_query_image(renderer, f.world, f.scene);
    const auto tp = Clock::now();
    write_png(png, q.image.width, q.image.height, 3, q.image.pixels);
    const auto t1 = Clock::now();
    png_s += std::chrono::duration<double>(t1 - tp).count();
    // the same scene rendered bare and read back
    renderer.render_bare(rgb.data());
    const auto t2 = Clock::now();
    const double dq = std::chrono::duration<double>(t1 - t0).count();
    query_s += dq;
    bare_s += std::chrono::duration<double>(t2 - t1).count();
    state.SetIterationTime(dq);
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["query_ms"] = 1e3 * query_s / n;
  state.counters["bare_ms"] = 1e3 * bare_s / n;
  state.counters["png_ms"] = 1e3 * png_s / n;
  state.counters["ratio"] = query_s / bare_s;
  state.counters["geoms"] = renderer.scene_geoms();
  std::filesystem::remove(png);
}
BENCHMARK(BM_QueryImage1280VsBareRender)->Arg(0)->Arg(4)->ArgName("samples")->UseManualTime()->Unit(benchmark::kMillisecond)->MinTime(3.0);

// The same query image through QueryImageCache (the study's renderer): the map with the rules drawn
// once, then per image the query's shapes over the obstacles, the composition, labels, panel and PNG;
// wall time per image and CPU time of the whole process per image (llvmpipe rasterises on its own
// threads), for the default full drawing (arg 0) and the cache (arg 1).
void BM_QueryImageCached(benchmark::State& state) {
  static FacilityQuery f;
  render::GlContext gl;
  render::Renderer renderer(gl, *f.model);
  render::QueryImageCache cache(renderer, f.world);
  const bool cached = state.range(0) != 0;
  const std::clock_t c0 = std::clock();
  for (auto _ : state) {
    const render::QueryImage q = cached ? cache.render(f.scene) : render::render_query_image(renderer, f.world, f.scene);
    benchmark::DoNotOptimize(encode_png(q.image.width, q.image.height, 3, q.image.pixels).size());
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["process_cpu_ms"] = 1e3 * static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC / n;
  state.counters["maps_drawn"] = cache.maps_drawn();
}
BENCHMARK(BM_QueryImageCached)->Arg(0)->Arg(1)->ArgName("cached")->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

// A renderer's start-up: mjr_makeContext of the facility (why commands keep one renderer alive).
void BM_RendererStartup(benchmark::State& state) {
  static FacilityQuery f;
  render::GlContext gl;
  for (auto _ : state) {
    render::Renderer renderer(gl, *f.model);
    benchmark::DoNotOptimize(renderer.max_width());
  }
}
BENCHMARK(BM_RendererStartup)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
