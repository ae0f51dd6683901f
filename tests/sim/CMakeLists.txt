aplnav_test(${CMAKE_CURRENT_SOURCE_DIR}/simulation_test.cc DEPS aplnav_sim)
