# the aplnav command: flags, one library call per command, printing. The commands are a library
# (aplnav_app) so that their tests can link what they need; main.cc only runs the chosen one.
aplnav_library(aplnav_app
  SOURCES
    errors.cc
    flags.cc
    world_commands.cc
    plan_commands.cc
    sim_commands.cc
    render_commands.cc
    teleop_commands.cc
    teleop_window.cc
    learn_commands.cc
    serve_commands.cc
    compare_commands.cc
    deploy_commands.cc
  DEPS aplnav_worlds aplnav_planner aplnav_sim aplnav_render aplnav_learning aplnav_study aplnav_deploy CLI11::CLI11
       nlohmann_json::nlohmann_json PkgConfig::GLFW)

add_executable(aplnav main.cc)
target_link_libraries(aplnav PRIVATE aplnav_app)
target_compile_options(aplnav PRIVATE ${APLNAV_WARNINGS})
