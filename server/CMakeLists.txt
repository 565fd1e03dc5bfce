# nonobtuse-server: the HTTP service around the core pipeline. Threads, jobs and
# HTTP live here and never in core/.
find_package(PkgConfig REQUIRED)
# Debian's cpp-httplib is a compiled library; its .pc carries the feature
# defines (OpenSSL, zlib, brotli) that the header must see to match the .so.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(OpenSSL REQUIRED)
find_package(Threads REQUIRED)

# The contract is compiled in, so GET /v1/openapi.yaml serves exactly the
# reviewed file of this source tree.
set(NONOBTUSE_PROTO_DIR ${PROJECT_SOURCE_DIR}/proto)
file(GLOB NONOBTUSE_SCHEMA_FILES CONFIGURE_DEPENDS ${NONOBTUSE_PROTO_DIR}/schemas/*.schema.json)
set(NONOBTUSE_EMBEDDED_CPP ${CMAKE_CURRENT_BINARY_DIR}/embedded_files.cpp)
add_custom_command(
  OUTPUT ${NONOBTUSE_EMBEDDED_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${NONOBTUSE_EMBEDDED_CPP} -DPROTO_DIR=${NONOBTUSE_PROTO_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_files.cmake
  DEPENDS ${NONOBTUSE_PROTO_DIR}/openapi.yaml ${NONOBTUSE_SCHEMA_FILES}
          ${CMAKE_CURRENT_SOURCE_DIR}/embed_files.cmake
  COMMENT "Embedding proto/openapi.yaml and proto/schemas into the server")

add_library(nonobtuse_server_lib STATIC
  config.cpp
  log.cpp
  metrics.cpp
  routes.cpp
  service.cpp
  upload.cpp
  util.cpp
  jobs/job.cpp
  jobs/job_store.cpp
  jobs/webhook.cpp
  ${NONOBTUSE_EMBEDDED_CPP})
target_include_directories(nonobtuse_server_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(nonobtuse_server_lib
  PUBLIC remesh_core nonobtuse_proto nlohmann_json::nlohmann_json PkgConfig::HTTPLIB
         OpenSSL::Crypto Threads::Threads)
target_compile_definitions(nonobtuse_server_lib PUBLIC
  NONOBTUSE_VERSION="${PROJECT_VERSION}")

add_executable(nonobtuse-server main.cpp)
target_link_libraries(nonobtuse-server PRIVATE nonobtuse_server_lib)
