# The browser end-to-end tests of the study interface (Playwright on Debian's chromium), label e2e:
# a participant's whole session (study_e2e.mjs) and the experimenter's view with a two-condition
# design, a token re-issue and a withdrawal (admin_e2e.mjs). Each exits 77, reported by CTest as
# skipped, when chromium or playwright-core is missing.
find_program(APLNAV_NODE node)
foreach(name study_interface experimenter_view)
  if(name STREQUAL "study_interface")
    set(script study_e2e.mjs)
  else()
    set(script admin_e2e.mjs)
  endif()
  if(APLNAV_NODE)
    add_test(NAME e2e/${name}
      COMMAND ${APLNAV_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/${script} $<TARGET_FILE:aplnav> ${PROJECT_SOURCE_DIR}
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  else()
    add_test(NAME e2e/${name}
      COMMAND sh -c "echo 'SKIP: node is missing (Debian packages nodejs, npm)'; exit 77")
  endif()
  set_tests_properties(e2e/${name} PROPERTIES LABELS e2e SKIP_RETURN_CODE 77 TIMEOUT 300)
endforeach()
