aplnav_test(world_commands_test.cc DEPS aplnav_worlds)
