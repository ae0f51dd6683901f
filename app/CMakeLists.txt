# the study interface without HTTP (SQLite store, phases, questionnaires, export), usable by tests and tools
aplnav_library(aplnav_study
  SOURCES study_db.cc study_flow.cc study_export.cc study_engines.cc
  DEPS aplnav_worlds aplnav_planner nlohmann_json::nlohmann_json PkgConfig::SQLITE3)

# the study interface's query images on the OSMesa renderer
aplnav_library(aplnav_study_render
  SOURCES study_render.cc
  DEPS aplnav_study aplnav_render)

# the interaction phase on the learning session, and the study's results from real participants
aplnav_library(aplnav_study_learning
  SOURCES study_learner.cc study_results.cc
  DEPS aplnav_study aplnav_learning)

# the study interface's HTTP server
aplnav_library(aplnav_study_server
  SOURCES study_server.cc
  DEPS aplnav_study PkgConfig::HTTPLIB)

add_executable(aplnav
  main.cc
  world_commands.cc
  plan_commands.cc
  sim_commands.cc
  render_commands.cc
  teleop_commands.cc
  teleop_window.cc
  learn_commands.cc
  serve_commands.cc)
target_link_libraries(aplnav PRIVATE aplnav_worlds aplnav_planner aplnav_sim aplnav_render aplnav_learning
  aplnav_study aplnav_study_render aplnav_study_learning aplnav_study_server CLI11::CLI11 nlohmann_json::nlohmann_json
  PkgConfig::GLFW)
target_compile_options(aplnav PRIVATE -Wall -Wextra)
