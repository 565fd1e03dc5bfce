# Tests of the HTTP service: unit tests of its queue, store and parsers
# (GoogleTest), end-to-end suites against a real server on loopback (node
# --test, one ctest entry per file), and the upload fuzzer (clang only).

file(GLOB SERVER_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(server_unit_tests ${SERVER_TEST_SOURCES})
target_link_libraries(server_unit_tests PRIVATE nonobtuse_server_lib GTest::gtest_main)
gtest_discover_tests(server_unit_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

set(SERVER_TEST_ENV
  "NONOBTUSE_SERVER_BIN=$<TARGET_FILE:nonobtuse-server>;NONOBTUSE_BIN=$<TARGET_FILE:nonobtuse>;NONOBTUSE_SHARED_MESHES=${NONOBTUSE_SHARED_MESHES}")
foreach(suite api bad_uploads lifecycle auth tenants page_keys load docker openapi redis)
  add_test(NAME server_${suite}
           COMMAND ${NODE_EXECUTABLE} --test ${CMAKE_CURRENT_SOURCE_DIR}/${suite}.test.mjs)
  set_tests_properties(server_${suite} PROPERTIES TIMEOUT 300 ENVIRONMENT "${SERVER_TEST_ENV}")
endforeach()
# The load suite wants the machine to itself: its numbers are the ones quoted.
set_tests_properties(server_load PROPERTIES RUN_SERIAL TRUE)

option(NONOBTUSE_BUILD_FUZZERS "Build the libFuzzer targets (needs clang)" OFF)
if(NONOBTUSE_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "NONOBTUSE_BUILD_FUZZERS needs clang: -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # Coverage-guided only if the decoders are instrumented too, not just the entry point.
  set(FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined)
  set_property(TARGET remesh_core APPEND PROPERTY COMPILE_OPTIONS ${FUZZ_FLAGS})
  add_executable(fuzz_upload fuzz_upload.cpp ${PROJECT_SOURCE_DIR}/server/upload.cpp
                             ${PROJECT_SOURCE_DIR}/server/jobs/webhook.cpp
                             ${PROJECT_SOURCE_DIR}/server/log.cpp ${PROJECT_SOURCE_DIR}/server/util.cpp
                             ${PROJECT_SOURCE_DIR}/server/jobs/job.cpp)
  target_include_directories(fuzz_upload PRIVATE ${PROJECT_SOURCE_DIR}/server)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(FUZZ_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
  find_package(OpenSSL REQUIRED)
  target_link_libraries(fuzz_upload PRIVATE remesh_core nonobtuse_proto PkgConfig::FUZZ_HTTPLIB OpenSSL::Crypto)
  target_compile_options(fuzz_upload PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_upload PRIVATE -fsanitize=fuzzer,address,undefined)
  # Seed corpus: the shared meshes (GLB, Draco GLB) plus a raw Draco stream and small glTFs.
  set(FUZZ_CORPUS ${CMAKE_CURRENT_BINARY_DIR}/fuzz_corpus)
  add_test(NAME fuzz_upload_corpus
           COMMAND ${NODE_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/make_fuzz_corpus.mjs ${FUZZ_CORPUS})
  set_tests_properties(fuzz_upload_corpus PROPERTIES FIXTURES_SETUP fuzz_corpus
    ENVIRONMENT "NONOBTUSE_SHARED_MESHES=${NONOBTUSE_SHARED_MESHES}")
  add_test(NAME fuzz_upload
           COMMAND fuzz_upload -max_total_time=60 -max_len=200000 -rss_limit_mb=2048 -timeout=20
                   -print_final_stats=1 -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/ ${FUZZ_CORPUS})
  set_tests_properties(fuzz_upload PROPERTIES FIXTURES_REQUIRED fuzz_corpus TIMEOUT 180
    ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1;UBSAN_OPTIONS=print_stacktrace=1")
endif()
