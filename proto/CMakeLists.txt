# nonobtuse_proto: JSON <-> core structs. The CLI and the server link it, so the
# CLI's --report and the server's report are the same bytes.
add_library(nonobtuse_proto STATIC cpp/report_json.cpp)
target_include_directories(nonobtuse_proto PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cpp)
target_link_libraries(nonobtuse_proto PUBLIC remesh_core nlohmann_json::nlohmann_json)
