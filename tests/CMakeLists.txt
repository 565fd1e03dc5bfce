find_package(GTest REQUIRED)
include(GoogleTest)

# Where the real meshes live (never copied into the repo).
get_filename_component(NONOBTUSE_SHARED_MESHES ${PROJECT_SOURCE_DIR}/../shared/meshes ABSOLUTE)
set(NONOBTUSE_TEST_TOOLS ${PROJECT_SOURCE_DIR}/tests/tools)

file(GLOB CORE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/*.cpp)
add_executable(core_tests ${CORE_TEST_SOURCES})
target_link_libraries(core_tests PRIVATE remesh_core GTest::gtest_main GTest::gmock)
target_compile_definitions(core_tests PRIVATE
  NONOBTUSE_SHARED_MESHES="${NONOBTUSE_SHARED_MESHES}"
  NONOBTUSE_TEST_TOOLS="${NONOBTUSE_TEST_TOOLS}")
gtest_discover_tests(core_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
