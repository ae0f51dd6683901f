// Speed of the readiness check of a world for a study (`aplnav world check`, and the study server before
// it listens): the embedded facility at the default options, the world loaded in every iteration as the
// commands load it; and the facility with a snap tolerance no lattice keeps, so that the search for the
// coarsest lattice builds the graph at every spacing it tries, down to 0.1 m (the longest a check takes
// on that map).
#include <benchmark/benchmark.h>

#include "planner/readiness.h"
#include "planner/scenario.h"
#include "worlds/world.h"

namespace {

using namespace aplnav;
using namespace aplnav::planner;

void BM_ReadinessFacility(benchmark::State& state) {
  bool ready = false;
  double build_s = 0.0;
  for (auto _ : state) {
    const Readiness r = check_readiness(ScenarioOptions{});
    ready = r.ready();
    build_s = r.build_s;
    benchmark::DoNotOptimize(ready);
  }
  state.counters["ready"] = ready;
  state.counters["graph_build_ms"] = 1e3 * build_s;
}
BENCHMARK(BM_ReadinessFacility)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ReadinessFacilitySearchAll(benchmark::State& state) {
  const World world = load_world(default_world_dir());
  ScenarioOptions o;
  o.lattice.snap_tolerance_m = 0.01;  // no spacing of the search puts every point of interest this close
  int tried = 0;
  for (auto _ : state) {
    const Readiness r = check_readiness(world, o);
    tried = static_cast<int>(r.search.size());
    benchmark::DoNotOptimize(tried);
  }
  state.counters["spacings"] = tried;
}
BENCHMARK(BM_ReadinessFacilitySearchAll)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

}  // namespace
