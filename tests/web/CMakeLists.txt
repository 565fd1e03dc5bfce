# The web page at /: its files as served (node --test, no browser), and the page
# itself in headless chromium driven by playwright-core (tests/tools). The
# browser test leaves a screenshot in test-artifacts/ of the build dir.
set(WEB_TEST_ENV
  "NONOBTUSE_SERVER_BIN=$<TARGET_FILE:nonobtuse-server>;NONOBTUSE_SHARED_MESHES=${NONOBTUSE_SHARED_MESHES};NONOBTUSE_TEST_ARTIFACTS=${CMAKE_BINARY_DIR}/test-artifacts")
foreach(suite serving page material big)
  add_test(NAME web_${suite}
           COMMAND ${NODE_EXECUTABLE} --test ${CMAKE_CURRENT_SOURCE_DIR}/${suite}.test.mjs)
  set_tests_properties(web_${suite} PROPERTIES TIMEOUT 300 ENVIRONMENT "${WEB_TEST_ENV}")
endforeach()
