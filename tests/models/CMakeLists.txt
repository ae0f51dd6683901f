aplnav_test(package_path_test.cc DEPS aplnav_models)
aplnav_test(mesh_import_test.cc DEPS aplnav_models)
aplnav_test(robot_model_test.cc DEPS aplnav_models)
