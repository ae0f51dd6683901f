# The browser end-to-end test of the study interface (Playwright on Debian's chromium), label e2e.
# It exits 77, reported by CTest as skipped, when chromium or playwright-core is missing.
find_program(APLNAV_NODE node)
if(APLNAV_NODE)
  add_test(NAME e2e/study_interface
    COMMAND ${APLNAV_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/study_e2e.mjs $<TARGET_FILE:aplnav> ${PROJECT_SOURCE_DIR}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
else()
  add_test(NAME e2e/study_interface
    COMMAND sh -c "echo 'SKIP: node is missing (Debian packages nodejs, npm)'; exit 77")
endif()
set_tests_properties(e2e/study_interface PROPERTIES LABELS e2e SKIP_RETURN_CODE 77 TIMEOUT 300)
