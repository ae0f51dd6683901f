# Catch2 v2 tests, one executable per source file, discovered into CTest.
add_library(aplnav_test_main STATIC test_main.cc)
target_link_libraries(aplnav_test_main PUBLIC Catch2::Catch2 aplnav_worlds)
target_include_directories(aplnav_test_main PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(aplnav_test_main PUBLIC
  APLNAV_SHARED_DATA_DIR="${APLNAV_SHARED_DATA_DIR}"
  APLNAV_BINARY="$<TARGET_FILE:aplnav>")

add_subdirectory(worlds)
add_subdirectory(learning)
