aplnav_test(lattice_graph_test.cc DEPS aplnav_planner)
