cmake_minimum_required(VERSION 3.25)
project(aplnav VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(AplnavDeps)
include(AplnavTargets)
include(GNUInstallDirs)

# the installed data folder (worlds, models, the study page), and the way from the installed aplnav to it,
# which worlds/data_dir.cc follows at run time (so an installed prefix can be moved as a whole)
set(APLNAV_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/aplnav)
file(RELATIVE_PATH APLNAV_DATA_FROM_BINDIR ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_DATADIR}/aplnav)

# the shared third-party data the tests may use
get_filename_component(APLNAV_SHARED_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../shared/data ABSOLUTE)

enable_testing()

# `make test-asan`: the whole suite built with AddressSanitizer and UndefinedBehaviorSanitizer (any UB aborts)
option(APLNAV_SANITIZE "Build everything with -fsanitize=address,undefined" OFF)
if(APLNAV_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
# `make fuzz`: the libFuzzer harnesses in fuzz/ (clang only), with every library instrumented for coverage;
# with APLNAV_SANITIZE the same build dir serves `make test-asan` too (the suite runs with the coverage
# hooks compiled in, which do nothing without libFuzzer)
option(APLNAV_FUZZ "Build the libFuzzer harnesses in fuzz/ (needs clang)" OFF)
if(APLNAV_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "aplnav: APLNAV_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  if(NOT APLNAV_SANITIZE)
    message(FATAL_ERROR "aplnav: APLNAV_FUZZ needs APLNAV_SANITIZE=ON (the harnesses run under ASan+UBSan)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# one library per top-level folder, linked in one direction:
# worlds -> planner -> learning; planner -> deploy; worlds, models -> sim -> render -> study; everything -> app
add_subdirectory(worlds)
add_subdirectory(planner)
add_subdirectory(learning)
add_subdirectory(deploy)
add_subdirectory(models)
add_subdirectory(sim)
add_subdirectory(render)
add_subdirectory(study)
add_subdirectory(app)
add_subdirectory(tests)
add_subdirectory(bench)
if(APLNAV_FUZZ)
  add_subdirectory(fuzz)
endif()

# `cmake --install` and the Debian package (`cpack -G DEB`)
include(AplnavInstall)
