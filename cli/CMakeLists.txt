add_executable(nonobtuse main.cpp)
target_link_libraries(nonobtuse PRIVATE remesh_core nonobtuse_proto)
