# Finds every dependency of aplnav; a missing one stops configuration with the Debian package to install.

# aplnav_require(<package> <debian package> [find_package args...])
macro(aplnav_require name debian_pkg)
  find_package(${name} ${ARGN} QUIET)
  if(NOT ${name}_FOUND)
    message(FATAL_ERROR
      "aplnav: dependency '${name}' not found. Install the Debian package '${debian_pkg}' "
      "(apt-get install ${debian_pkg}), or run scripts/install-deps.")
  endif()
endmacro()

# aplnav_require_pc(<prefix> <pkg-config module> <debian package>) defines PkgConfig::<prefix>
macro(aplnav_require_pc prefix module debian_pkg)
  pkg_check_modules(${prefix} QUIET IMPORTED_TARGET ${module})
  if(NOT ${prefix}_FOUND)
    message(FATAL_ERROR
      "aplnav: pkg-config module '${module}' not found. Install the Debian package '${debian_pkg}' "
      "(apt-get install ${debian_pkg}), or run scripts/install-deps.")
  endif()
endmacro()

find_package(PkgConfig QUIET)
if(NOT PkgConfig_FOUND)
  message(FATAL_ERROR "aplnav: pkg-config not found. Install the Debian package 'pkg-config'.")
endif()

aplnav_require(Eigen3 libeigen3-dev 3.3 NO_MODULE)
aplnav_require(yaml-cpp libyaml-cpp-dev)
aplnav_require(nlohmann_json nlohmann-json3-dev 3.2)
aplnav_require(PNG libpng-dev)
aplnav_require(CLI11 libcli11-dev)
aplnav_require(mujoco libmujoco-dev 2.2.2)
# Debian's mujoco target lists include folders of packages it does not depend on (libqhull-dev);
# a missing one would only fail at generate time with a message that names no package
get_target_property(_mujoco_includes mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
foreach(_dir IN LISTS _mujoco_includes)
  if(NOT EXISTS "${_dir}")
    if(_dir MATCHES "qhull")
      message(FATAL_ERROR "aplnav: ${_dir}, needed by libmujoco-dev's CMake target, is missing. Install the "
        "Debian package 'libqhull-dev' (apt-get install libqhull-dev), or run scripts/install-deps.")
    else()
      message(FATAL_ERROR "aplnav: ${_dir}, needed by libmujoco-dev's CMake target, is missing.")
    endif()
  endif()
endforeach()
aplnav_require(urdfdom liburdfdom-dev)
aplnav_require(assimp libassimp-dev)
aplnav_require(Catch2 catch2 2)
aplnav_require(benchmark libbenchmark-dev)
aplnav_require(Boost libboost-math-dev 1.74)
aplnav_require_pc(OSMESA osmesa libosmesa6-dev)
# map images in every format Nav2's map_server reads (it reads them through GraphicsMagick)
aplnav_require_pc(GRAPHICSMAGICK GraphicsMagick libgraphicsmagick1-dev)
# the study interface: HTTP server, its HTTPS (OpenSSL 3) and its SQLite store
aplnav_require_pc(HTTPLIB cpp-httplib libcpp-httplib-dev)
aplnav_require(OpenSSL libssl-dev 3)
aplnav_require_pc(SQLITE3 sqlite3 libsqlite3-dev)
# the teleoperation window
aplnav_require_pc(GLFW glfw3 libglfw3-dev)

# GLPK ships neither a CMake config nor a pkg-config file on Debian 12
find_path(GLPK_INCLUDE_DIR glpk.h)
find_library(GLPK_LIBRARY glpk)
if(NOT GLPK_INCLUDE_DIR OR NOT GLPK_LIBRARY)
  message(FATAL_ERROR
    "aplnav: GLPK not found. Install the Debian package 'libglpk-dev' (apt-get install libglpk-dev), "
    "or run scripts/install-deps.")
endif()
add_library(aplnav_glpk INTERFACE)
target_include_directories(aplnav_glpk INTERFACE ${GLPK_INCLUDE_DIR})
target_link_libraries(aplnav_glpk INTERFACE ${GLPK_LIBRARY})
add_library(GLPK::GLPK ALIAS aplnav_glpk)
