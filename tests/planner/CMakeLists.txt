aplnav_test(lattice_graph_test.cc DEPS aplnav_planner)
aplnav_test(rules_test.cc DEPS aplnav_planner)
aplnav_test(constraints_test.cc DEPS aplnav_planner)
