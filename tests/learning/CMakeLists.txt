# Tests of learning/: one file per source file.
set(here ${CMAKE_CURRENT_SOURCE_DIR})
aplnav_test(${here}/feasible_space_test.cc DEPS aplnav_learning)
aplnav_test(${here}/policy_test.cc DEPS aplnav_learning)
aplnav_test(${here}/session_test.cc DEPS aplnav_learning)
aplnav_test(${here}/query_selection_test.cc DEPS aplnav_learning)
aplnav_test(${here}/users_test.cc DEPS aplnav_learning)
aplnav_test(${here}/session_log_test.cc DEPS aplnav_learning)
aplnav_test(${here}/stats_test.cc DEPS aplnav_learning)
