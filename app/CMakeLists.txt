add_executable(aplnav
  main.cc
  world_commands.cc
  plan_commands.cc
  sim_commands.cc
  render_commands.cc
  teleop_commands.cc
  teleop_window.cc
  learn_commands.cc)
target_link_libraries(aplnav PRIVATE aplnav_worlds aplnav_planner aplnav_sim aplnav_render aplnav_learning CLI11::CLI11
  nlohmann_json::nlohmann_json PkgConfig::GLFW)
target_compile_options(aplnav PRIVATE -Wall -Wextra)
