# The learner (paper sections 3.3-3.5, 4.2.3): feasible space, policies, sessions, users, logs, study.
# No MuJoCo or OpenGL here.
find_package(Threads REQUIRED)
aplnav_library(aplnav_learning
  SOURCES
    feasible_space.cc
    posterior.cc
    learner.cc
    problem.cc
    policy.cc
    policy_registry.cc
    policy_minvertex.cc
    policy_vertexsearch.cc
    policy_random.cc
    policy_maxregret.cc
    policy_scored.cc
    policy_volume.cc
    policy_infogain.cc
    query_selection.cc
    session.cc
    users.cc
    stats.cc
    report.cc
    session_log.cc
    planner_problem.cc
    participants.cc
    study.cc
    session_context.cc
    learn.cc
    diagnostics.cc
    compare.cc
    shards.cc
  DEPS aplnav_planner aplnav_worlds GLPK::GLPK Eigen3::Eigen nlohmann_json::nlohmann_json Boost::headers Threads::Threads)
