# Helpers shared by every folder's CMakeLists.txt.

# The warnings of our own code. GCC 12's -Wrestrict reports a memcpy overlap inside libstdc++'s
# std::string when `"literal" + std::string&&` is inlined at -O2 (a known false positive of that
# compiler: the ranges it names are impossible), so it is off for GCC; clang keeps its own checks.
set(APLNAV_WARNINGS -Wall -Wextra $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)

# aplnav_library(<name> SOURCES ... [DEPS ...]): the library of one top-level folder
function(aplnav_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PUBLIC ${ARG_DEPS})
  target_compile_options(${name} PRIVATE ${APLNAV_WARNINGS} -Wpedantic)
endfunction()

# aplnav_test(<file.cc> DEPS ... [LABELS ...] [SANITIZE_ENV VAR=VALUE ...]) in tests/<folder>/CMakeLists.txt:
# one Catch2 test executable test_<folder>_<file>, its test cases registered in CTest as
# <folder>/<test name>; SANITIZE_ENV is the tests' environment in the sanitizer build (APLNAV_SANITIZE)
include(Catch)
function(aplnav_test source)
  cmake_parse_arguments(ARG "" "" "DEPS;LABELS;SANITIZE_ENV" ${ARGN})
  # the test's folder (tests/<folder>/) names it; the source is relative to that folder
  get_filename_component(folder ${CMAKE_CURRENT_SOURCE_DIR} NAME)
  if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${source})
    get_filename_component(source ${source} NAME)
  endif()
  get_filename_component(stem ${source} NAME_WE)
  set(target test_${folder}_${stem})
  add_executable(${target} ${source})
  target_link_libraries(${target} PRIVATE aplnav_test_main ${ARG_DEPS})
  target_compile_options(${target} PRIVATE ${APLNAV_WARNINGS})
  set(props "")
  # each property's value one list element (several labels or variables kept together)
  if(ARG_LABELS)
    string(REPLACE ";" "\\;" labels "${ARG_LABELS}")
    list(APPEND props LABELS "${labels}")
  endif()
  if(APLNAV_SANITIZE AND ARG_SANITIZE_ENV)
    string(REPLACE ";" "\\;" env "${ARG_SANITIZE_ENV}")
    list(APPEND props ENVIRONMENT "${env}")
  endif()
  if(props)
    set(props PROPERTIES ${props})
  endif()
  # --warn NoTests: a CTest entry whose filter matches no test case fails instead of passing empty
  # (CatchAddTests splits a test name at a semicolon into two entries that each match nothing: such a
  # name now fails the suite rather than never running)
  catch_discover_tests(${target} TEST_PREFIX "${folder}/" WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                       EXTRA_ARGS --warn NoTests ${props})
endfunction()
