find_package(Threads REQUIRED)
aplnav_library(aplnav_planner
  SOURCES
    lattice_graph.cc
    constraints.cc
    search.cc
    metrics.cc
    scenario.cc
    graph_export.cc
    readiness.cc
  DEPS aplnav_worlds nlohmann_json::nlohmann_json Threads::Threads)
