aplnav_library(aplnav_learning
  SOURCES
    feasible_space.cc
  DEPS aplnav_worlds GLPK::GLPK Eigen3::Eigen nlohmann_json::nlohmann_json Boost::headers)
