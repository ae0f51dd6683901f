aplnav_test(simulation_test.cc DEPS aplnav_sim)
