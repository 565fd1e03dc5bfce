# nonobtuse-server: the HTTP service around the core pipeline. Threads, jobs and
# HTTP live here and never in core/.
find_package(PkgConfig REQUIRED)
# Debian's cpp-httplib is a compiled library; its .pc carries the feature
# defines (OpenSSL, zlib, brotli) that the header must see to match the .so.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
# The Redis queue backend (--queue redis://).
pkg_check_modules(HIREDIS REQUIRED IMPORTED_TARGET hiredis)
find_package(OpenSSL REQUIRED)
find_package(Threads REQUIRED)

# The contract is compiled in, so GET /v1/openapi.yaml serves exactly the
# reviewed file of this source tree.
set(NONOBTUSE_PROTO_DIR ${PROJECT_SOURCE_DIR}/proto)
file(GLOB NONOBTUSE_SCHEMA_FILES CONFIGURE_DEPENDS ${NONOBTUSE_PROTO_DIR}/schemas/*.schema.json)
set(NONOBTUSE_EMBEDDED_CPP ${CMAKE_CURRENT_BINARY_DIR}/embedded_files.cpp)
add_custom_command(
  OUTPUT ${NONOBTUSE_EMBEDDED_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${NONOBTUSE_EMBEDDED_CPP} -DDIR=${NONOBTUSE_PROTO_DIR}
          -DFILES=openapi.yaml,schemas/*.schema.json -DFUNCTION=embedded_file
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_files.cmake
  DEPENDS ${NONOBTUSE_PROTO_DIR}/openapi.yaml ${NONOBTUSE_SCHEMA_FILES}
          ${CMAKE_CURRENT_SOURCE_DIR}/embed_files.cmake
  COMMENT "Embedding proto/openapi.yaml and proto/schemas into the server"
  VERBATIM)

# The web page at / (web/): bundled by esbuild from web/node_modules (installed
# by scripts/install-npm; web/build.mjs says so when they are missing) into the
# build tree, then compiled in like proto/, so the binary alone serves it.
find_program(NODE_EXECUTABLE node REQUIRED)
set(NONOBTUSE_WEB_DIR ${PROJECT_SOURCE_DIR}/web)
set(NONOBTUSE_WEB_DIST ${CMAKE_CURRENT_BINARY_DIR}/web-dist)
file(GLOB NONOBTUSE_WEB_SOURCES CONFIGURE_DEPENDS ${NONOBTUSE_WEB_DIR}/src/*)
set(NONOBTUSE_WEB_CPP ${CMAKE_CURRENT_BINARY_DIR}/web_files.cpp)
add_custom_command(
  OUTPUT ${NONOBTUSE_WEB_CPP}
  COMMAND ${NODE_EXECUTABLE} ${NONOBTUSE_WEB_DIR}/build.mjs ${NONOBTUSE_WEB_DIST}
  COMMAND ${CMAKE_COMMAND} -DOUT=${NONOBTUSE_WEB_CPP} -DDIR=${NONOBTUSE_WEB_DIST} -DFILES=*
          -DFUNCTION=embedded_web_file -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_files.cmake
  DEPENDS ${NONOBTUSE_WEB_SOURCES} ${NONOBTUSE_WEB_DIR}/index.html ${NONOBTUSE_WEB_DIR}/build.mjs
          ${NONOBTUSE_WEB_DIR}/package-lock.json ${CMAKE_CURRENT_SOURCE_DIR}/embed_files.cmake
  COMMENT "Building web/ and embedding it into the server"
  VERBATIM)

add_library(nonobtuse_server_lib STATIC
  api_keys.cpp
  config.cpp
  log.cpp
  metrics.cpp
  routes.cpp
  service.cpp
  upload.cpp
  util.cpp
  web_page.cpp
  redis_client.cpp
  redis_queue.cpp
  jobs/blob_store.cpp
  jobs/job.cpp
  jobs/job_store.cpp
  jobs/webhook.cpp
  ${NONOBTUSE_EMBEDDED_CPP}
  ${NONOBTUSE_WEB_CPP})
target_include_directories(nonobtuse_server_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(nonobtuse_server_lib
  PUBLIC remesh_core nonobtuse_proto nlohmann_json::nlohmann_json PkgConfig::HTTPLIB
         OpenSSL::Crypto PkgConfig::HIREDIS Threads::Threads)
target_compile_definitions(nonobtuse_server_lib PUBLIC
  NONOBTUSE_VERSION="${PROJECT_VERSION}")

add_executable(nonobtuse-server main.cpp)
target_link_libraries(nonobtuse-server PRIVATE nonobtuse_server_lib)
