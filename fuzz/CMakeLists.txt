# libFuzzer harnesses, one per input format (fuzz/README.md); built with -DAPLNAV_FUZZ=ON (clang) by `make fuzz`.
# aplnav_fuzzer(<name> DEPS ...): fuzz_<name> from fuzz/<name>.cc
function(aplnav_fuzzer name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  add_executable(fuzz_${name} ${name}.cc)
  target_link_libraries(fuzz_${name} PRIVATE ${ARG_DEPS})
  target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_options(fuzz_${name} PRIVATE ${APLNAV_WARNINGS})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(fuzz_${name} PRIVATE APLNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endfunction()

aplnav_fuzzer(map_yaml DEPS aplnav_worlds)
aplnav_fuzzer(world_yaml DEPS aplnav_worlds)
aplnav_fuzzer(rules_yaml DEPS aplnav_worlds)
aplnav_fuzzer(image DEPS aplnav_worlds)
aplnav_fuzzer(teleop_script DEPS aplnav_sim)
aplnav_fuzzer(session_log DEPS aplnav_learning)
aplnav_fuzzer(study_api DEPS aplnav_study)
