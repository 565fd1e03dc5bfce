# remesh_core: mesh I/O, geometry, quality report and the remeshing methods.
# No HTTP, no long-lived threads (data-parallel loops through parallel/parallel_for.h only),
# no JSON library in its public interface.
find_package(Threads REQUIRED)
file(GLOB_RECURSE CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(remesh_core STATIC ${CORE_SOURCES})
target_include_directories(remesh_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(remesh_core PUBLIC _USE_MATH_DEFINES)
target_link_libraries(remesh_core
  PUBLIC OpenMeshCore Eigen3::Eigen Threads::Threads
  PRIVATE draco::draco meshoptimizer::meshoptimizer nlohmann_json::nlohmann_json)
set_target_properties(remesh_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
