aplnav_test(world_commands_test.cc DEPS aplnav_worlds)
aplnav_test(study_db_test.cc DEPS aplnav_study)
aplnav_test(study_flow_test.cc DEPS aplnav_study)
aplnav_test(study_server_test.cc DEPS aplnav_study_server PkgConfig::HTTPLIB)
