find_package(GTest REQUIRED)
include(GoogleTest)

# Where the real meshes live (never copied into the repo).
get_filename_component(NONOBTUSE_SHARED_MESHES ${PROJECT_SOURCE_DIR}/../shared/meshes ABSOLUTE)
set(NONOBTUSE_TEST_TOOLS ${PROJECT_SOURCE_DIR}/tests/tools)

file(GLOB CORE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/*.cpp)
add_executable(core_tests ${CORE_TEST_SOURCES})
# meshoptimizer's encoder builds the meshopt-compressed glTF the reader tests decode.
target_link_libraries(core_tests PRIVATE remesh_core meshoptimizer::meshoptimizer GTest::gtest_main GTest::gmock)
target_compile_definitions(core_tests PRIVATE
  NONOBTUSE_SHARED_MESHES="${NONOBTUSE_SHARED_MESHES}"
  NONOBTUSE_TEST_TOOLS="${NONOBTUSE_TEST_TOOLS}")
gtest_discover_tests(core_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# End-to-end tests of the CLI, driven by node's test runner (one ctest entry per file).
find_program(NODE_EXECUTABLE node REQUIRED)
foreach(suite report remesh errors)
  add_test(NAME cli_${suite} COMMAND ${NODE_EXECUTABLE} --test ${CMAKE_CURRENT_SOURCE_DIR}/cli/${suite}.test.mjs)
  set_tests_properties(cli_${suite} PROPERTIES TIMEOUT 600 ENVIRONMENT
    "NONOBTUSE_BIN=$<TARGET_FILE:nonobtuse>;NONOBTUSE_SHARED_MESHES=${NONOBTUSE_SHARED_MESHES}")
endforeach()

# The JSON Schemas of proto/ compile, and the examples validate against them.
add_test(NAME proto_schemas COMMAND ${NODE_EXECUTABLE} --test ${CMAKE_CURRENT_SOURCE_DIR}/proto/schemas.test.mjs)

# The HTTP service: unit tests, loopback end-to-end suites, the upload fuzzer.
add_subdirectory(server)

# The web page the server serves at /.
add_subdirectory(web)
