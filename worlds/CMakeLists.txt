aplnav_library(aplnav_worlds
  SOURCES
    errors.cc
    yaml_io.cc
    geometry.cc
    image_io.cc
    image_magick.cc
    occupancy_map.cc
    world.cc
    world_init.cc
    layout.cc
    rules.cc
    data_dir.cc
    input_file.cc
  DEPS Eigen3::Eigen yaml-cpp PNG::PNG PkgConfig::GRAPHICSMAGICK)
# where this build came from and where the installed data lies, known to data_dir.cc alone
set_property(SOURCE data_dir.cc APPEND PROPERTY COMPILE_DEFINITIONS
  APLNAV_BUILD_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  APLNAV_BUILD_BINARY_DIR="${PROJECT_BINARY_DIR}"
  APLNAV_DATA_FROM_BINDIR="${APLNAV_DATA_FROM_BINDIR}")
