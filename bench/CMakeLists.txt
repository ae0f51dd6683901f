# Google Benchmark: `make bench` builds and runs aplnav_bench. Not part of the default build.
add_executable(aplnav_bench EXCLUDE_FROM_ALL
  bench_main.cc
  worlds_bench.cc
  planner_bench.cc
  sim_bench.cc
  render_bench.cc
  learning_bench.cc
  study_bench.cc
  readiness_bench.cc
  teleop_bench.cc)
target_link_libraries(aplnav_bench PRIVATE aplnav_worlds aplnav_planner aplnav_sim aplnav_render aplnav_learning
  aplnav_study PkgConfig::HTTPLIB
  Boost::headers benchmark::benchmark)
# the benchmarks read rule sets and the study page from the source tree
target_compile_definitions(aplnav_bench PRIVATE APLNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  APLNAV_SHARED_DATA_DIR="${APLNAV_SHARED_DATA_DIR}")
