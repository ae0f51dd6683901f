aplnav_library(aplnav_models
  SOURCES
    package_path.cc
    mesh_import.cc
    robot_model.cc
  DEPS aplnav_worlds Eigen3::Eigen urdfdom::urdfdom_model assimp::assimp)
