find_package(benchmark REQUIRED)

# Where the real meshes live (never copied into the repo), as for the tests.
get_filename_component(NONOBTUSE_BENCH_MESHES ${PROJECT_SOURCE_DIR}/../shared/meshes ABSOLUTE)

# The procedural meshes come from the tests' fixtures (tests/core/fixtures.h, no gtest in it).
add_executable(bench_surface_distance bench_surface_distance.cpp
  ${PROJECT_SOURCE_DIR}/tests/core/fixtures.cpp)
target_link_libraries(bench_surface_distance PRIVATE remesh_core benchmark::benchmark_main)
target_compile_definitions(bench_surface_distance PRIVATE
  NONOBTUSE_SHARED_MESHES="${NONOBTUSE_BENCH_MESHES}")
set_target_properties(bench_surface_distance PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# bench_transfer: the attribute transfer beside the default method's remeshing on the shared
# files with attributes (issue 16, item 7); no CGAL, no Google Benchmark.
get_filename_component(NONOBTUSE_BENCH_SHARED ${PROJECT_SOURCE_DIR}/../shared ABSOLUTE)
add_executable(bench_transfer bench_transfer.cpp)
target_link_libraries(bench_transfer PRIVATE remesh_core)
target_compile_definitions(bench_transfer PRIVATE
  NONOBTUSE_SHARED_DIR="${NONOBTUSE_BENCH_SHARED}")
set_target_properties(bench_transfer PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# bench_remesh: our methods against CGAL's PMP::isotropic_remeshing on the shared
# meshes (make bench). Off by default so that CGAL never slows the normal build;
# CGAL is linked by this program alone, and its headers come in as SYSTEM
# includes (CGAL::CGAL is an imported target) so -Wall -Wextra stay quiet on them.
# remesh_core itself is built exactly as in the normal build.
option(NONOBTUSE_BUILD_CGAL_BENCH "Build bench/bench_remesh (needs libcgal-dev)" OFF)
if(NONOBTUSE_BUILD_CGAL_BENCH)
  set(CGAL_DO_NOT_WARN_ABOUT_CMAKE_BUILD_TYPE TRUE)
  find_package(CGAL QUIET)
  if(CGAL_FOUND)
    add_executable(bench_remesh bench_remesh.cpp open_inputs.cpp)
    target_link_libraries(bench_remesh PRIVATE remesh_core CGAL::CGAL)
    target_compile_definitions(bench_remesh PRIVATE
      NONOBTUSE_SHARED_MESHES="${NONOBTUSE_BENCH_MESHES}")
    set_target_properties(bench_remesh PROPERTIES
      RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
  else()
    message(WARNING "NONOBTUSE_BUILD_CGAL_BENCH=ON but CGAL was not found "
                    "(apt-get install libcgal-dev): bench_remesh is not built")
  endif()
endif()
