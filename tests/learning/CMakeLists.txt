# Tests of learning/: one file per source file.
set(here ${CMAKE_CURRENT_SOURCE_DIR})
aplnav_test(${here}/feasible_space_test.cc DEPS aplnav_learning)
