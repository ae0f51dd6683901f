# Tests of the aplnav command (app/): each command run as a process, its output and files checked.
aplnav_test(errors_test.cc DEPS aplnav_app)
aplnav_test(world_commands_test.cc DEPS aplnav_worlds)
aplnav_test(plan_commands_test.cc DEPS aplnav_planner nlohmann_json::nlohmann_json)
aplnav_test(sim_commands_test.cc DEPS aplnav_sim nlohmann_json::nlohmann_json)
aplnav_test(sim_commands_long_test.cc DEPS aplnav_sim nlohmann_json::nlohmann_json LABELS long)
aplnav_test(teleop_commands_test.cc DEPS aplnav_sim nlohmann_json::nlohmann_json)
# under LeakSanitizer: the window's GL driver (Mesa's DRI module, loaded by GLFW through libGL and
# unloaded at exit) leaves 112 bytes that LSan can only place in an "<unknown module>", which no
# suppression can name; leak checking is off for the aplnav this test runs, memory errors stay on
aplnav_test(teleop_window_test.cc DEPS aplnav_sim nlohmann_json::nlohmann_json
            SANITIZE_ENV "ASAN_OPTIONS=detect_leaks=0:detect_stack_use_after_return=1:check_initialization_order=1")
aplnav_test(render_commands_test.cc DEPS aplnav_worlds)
aplnav_test(learn_commands_test.cc DEPS aplnav_learning)
aplnav_test(serve_commands_test.cc DEPS aplnav_study)
aplnav_test(compare_commands_test.cc DEPS aplnav_learning)
aplnav_test(deploy_commands_test.cc DEPS aplnav_worlds nlohmann_json::nlohmann_json)
aplnav_test(study_session_export_test.cc DEPS aplnav_study nlohmann_json::nlohmann_json)
