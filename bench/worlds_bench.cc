// Speed of map and world loading (issue 2: the 1536 x 1504 SLAM map loads in at most 0.5 s).
#include <filesystem>

#include <benchmark/benchmark.h>

#include "worlds/world.h"

namespace {

void BM_LoadSlamMap(benchmark::State& state) {
  const std::string path = std::string(APLNAV_SHARED_DATA_DIR) + "/maps/aws_small_warehouse_slam/map.yaml";
  if (!std::filesystem::exists(path)) {
    state.SkipWithError("../shared/data is absent");
    return;
  }
  for (auto _ : state) {
    aplnav::World world = aplnav::load_world(path);
    benchmark::DoNotOptimize(world.component_count());
  }
}
BENCHMARK(BM_LoadSlamMap)->Unit(benchmark::kMillisecond);

void BM_LoadFacility(benchmark::State& state) {
  for (auto _ : state) {
    aplnav::World world = aplnav::load_world(aplnav::default_world_dir());
    benchmark::DoNotOptimize(world.tasks.size());
  }
}
BENCHMARK(BM_LoadFacility)->Unit(benchmark::kMillisecond);

}  // namespace
