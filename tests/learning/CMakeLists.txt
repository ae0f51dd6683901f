# Tests of learning/: one file per source file (study_long_test.cc: the paper-sized study, label long).
set(here ${CMAKE_CURRENT_SOURCE_DIR})
aplnav_test(${here}/feasible_space_test.cc DEPS aplnav_learning)
aplnav_test(${here}/policy_test.cc DEPS aplnav_learning)
aplnav_test(${here}/session_test.cc DEPS aplnav_learning)
aplnav_test(${here}/query_selection_test.cc DEPS aplnav_learning)
aplnav_test(${here}/users_test.cc DEPS aplnav_learning)
aplnav_test(${here}/session_log_test.cc DEPS aplnav_learning)
aplnav_test(${here}/stats_test.cc DEPS aplnav_learning)
