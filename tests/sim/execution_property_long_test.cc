// Long (CTest label `long`, `make test-long`): the execution property of execution_property_test.cc
// with 16 tasks of any length per map and robot, as the audit drove them.
#define APLNAV_PROPERTY_TASKS 16
#define APLNAV_PROPERTY_REACH_M 0.0
#define APLNAV_PROPERTY_NAME "execution property (long): 16 random tasks of any length per map and robot reach the goal asked for, touching nothing"
#include "tests/sim/execution_property_test.cc"
